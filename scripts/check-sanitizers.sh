#!/usr/bin/env bash
# scripts/check-sanitizers.sh [asan|tsan|all] [ctest args...]: builds the suite
# with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/, every
# module) and with ThreadSanitizer (build-tsan/, the threaded modules: dem,
# trees, segment, odometry, whose TBB loops run over scans, slices and trees;
# TBB replaced by tests/sanitizers/tbb_shim so that TSan sees every hand-off)
# and runs ctest in each, niced. Any sanitizer report fails the test
# it happens in. Too slow for CI on two cores (a full ASan build alone takes
# longer than CI's 30 minutes); run it before every submission (README).
#   FORESTINV_ASAN_BUILD / FORESTINV_TSAN_BUILD  build directories
#   CXX / CC                                     compiler (default: clang++ / clang when present, else g++)
set -euo pipefail
cd "$(dirname "$0")/.."
which=${1:-all}
shift || true
src=$(pwd)
supp="$src/tests/sanitizers"
if [ -z "${CXX:-}" ]; then
  if command -v clang++ >/dev/null; then export CXX=clang++ CC=clang; else export CXX=g++ CC=gcc; fi
fi
jobs=$(nproc)

configure() {  # dir sanitizers
  [ -f "$1/CMakeCache.txt" ] && return
  cmake -S "$src" -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DFORESTINV_SANITIZE="$2" -DFORESTINV_BUILD_BENCH=OFF
}

status=0
if [ "$which" = asan ] || [ "$which" = all ]; then
  build=${FORESTINV_ASAN_BUILD:-build-asan}
  configure "$build" address,undefined
  nice -n 10 cmake --build "$build" -j"$jobs"
  # Leaks inside libraries forestinv does not own (their one-time globals)
  # are suppressed by name in tests/sanitizers/lsan.supp; ours are not.
  export ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:abort_on_error=0:${ASAN_OPTIONS:-}"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  start=$(date +%s)
  nice -n 10 ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 3600 "$@" || status=1
  echo "ASan+UBSan suite: $(( $(date +%s) - start )) s, $([ $status -eq 0 ] && echo clean || echo FAILURES)"
fi
if [ "$which" = tsan ] || [ "$which" = all ]; then
  build=${FORESTINV_TSAN_BUILD:-build-tsan}
  configure "$build" thread
  modules=(dem trees segment odometry)
  # Set before the build too: gtest_discover_tests runs each test binary when it is linked.
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp:${TSAN_OPTIONS:-}"
  # shellcheck disable=SC2046
  nice -n 10 cmake --build "$build" -j"$jobs" --target $(printf 'forestinv_%s_tests ' "${modules[@]}")
  start=$(date +%s)
  tstatus=0
  nice -n 10 ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 3600 \
    -L "^($(IFS='|'; echo "${modules[*]}"))\$" "$@" || tstatus=1
  echo "TSan suite (${modules[*]}): $(( $(date +%s) - start )) s, $([ $tstatus -eq 0 ] && echo clean || echo FAILURES)"
  [ $tstatus -eq 0 ] || status=1
fi
exit $status
