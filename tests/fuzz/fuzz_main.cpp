// The libFuzzer entry point of one target: FORESTINV_FUZZ_FUNCTION (set per
// executable by tests/fuzz/CMakeLists.txt) must return or throw
// forestinv::Error; any other exception escapes and libFuzzer reports it.
#include <cstddef>
#include <cstdint>

#include "forestinv/core/error.hpp"
#include "fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    forestinv::fuzz::FORESTINV_FUZZ_FUNCTION(data, size);
  } catch (const forestinv::Error&) {
    // A clear refusal is the expected outcome for most inputs.
  }
  return 0;
}
