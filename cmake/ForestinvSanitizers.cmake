# FORESTINV_SANITIZE=address,undefined or thread instruments every target (the
# libraries the tests and fuzzers link included); FORESTINV_FUZZ adds the
# libFuzzer coverage instrumentation, which needs clang.
if(FORESTINV_SANITIZE)
  add_compile_options(-fsanitize=${FORESTINV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${FORESTINV_SANITIZE})
endif()
# ThreadSanitizer cannot see the synchronisation inside Debian's (uninstrumented)
# libtbb, so every TSan build compiles forestinv's parallel loops against a
# std::thread stand-in for the part of TBB it uses (tests/sanitizers/tbb_shim).
if(FORESTINV_SANITIZE MATCHES "thread")
  include_directories(BEFORE ${PROJECT_SOURCE_DIR}/tests/sanitizers/tbb_shim)
endif()
if(FORESTINV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FORESTINV_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT FORESTINV_SANITIZE MATCHES "address")
    message(FATAL_ERROR "FORESTINV_FUZZ=ON needs -DFORESTINV_SANITIZE=address,undefined")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(FORESTINV_FUZZ AND NOT FORESTINV_BUILD_TESTS)
  message(FATAL_ERROR "FORESTINV_FUZZ=ON needs FORESTINV_BUILD_TESTS=ON (the seed writer uses tests/support)")
endif()
