#!/usr/bin/env bash
# scripts/fuzz.sh SECONDS [TARGET...]: builds the libFuzzer targets (clang,
# -fsanitize=fuzzer,address,undefined) in build-fuzz/, writes their seed
# corpora with forestinv's own writers, and runs each target for SECONDS
# (default 600), one after another, niced, with a 2 GB RSS limit. Every
# crash, leak, timeout or out-of-memory input lands in
# build-fuzz/findings/<target>/; copy it to tests/fuzz/regressions/<target>/
# once fixed, where the ordinary test suite replays it. Prints the
# executions each target reached. Exits non-zero when any target found
# something.
#   FORESTINV_FUZZ_BUILD=dir  build directory (default: build-fuzz)
#   FORESTINV_FUZZ_NO_BUILD=1 run the fuzzers as built (no rebuild first)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
build=${FORESTINV_FUZZ_BUILD:-build-fuzz}
all=(rosbag_scanner rosbag_reader ros1_messages mcap cdr_messages pointcloud2_layout db3 ros2_metadata las pcd ply
     config)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")

if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DFORESTINV_SANITIZE=address,undefined -DFORESTINV_FUZZ=ON -DFORESTINV_BUILD_BENCH=OFF
fi
[ -n "${FORESTINV_FUZZ_NO_BUILD:-}" ] || cmake --build "$build" -j"$(nproc)" --target fuzzers

seeds="$build/fuzz-seeds"
rm -rf "$seeds"
"$build/fuzz/forestinv_fuzz_seeds" "$seeds"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
summary=()
for t in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$corpus" "$findings"
  # Seeds, then every regression input (so a fix is fuzzed around too).
  cp -n "$seeds/$t"/* "$corpus"/ 2>/dev/null || true
  cp -n tests/fuzz/regressions/"$t"/* "$corpus"/ 2>/dev/null || true
  log="$build/findings/$t.log"
  echo "== $t: ${seconds} s"
  rc=0
  nice -n 10 "$build/fuzz/${t}_fuzz" "$corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len=65536 -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
  if [ "$rc" -ne 0 ]; then
    status=1
    summary+=("$t: FOUND SOMETHING after ${execs:-?} executions (exit $rc): $(ls "$findings" | head -3 | tr '\n' ' ') log $log")
  else
    summary+=("$t: ${execs:-?} executions in ${seconds} s, clean")
  fi
  echo "${summary[-1]}"
done
echo
printf '%s\n' "${summary[@]}"
exit $status
