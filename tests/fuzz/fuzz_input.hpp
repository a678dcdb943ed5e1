#pragma once
// Shared by the libFuzzer targets and by the regression test that replays
// their crashing inputs: most readers take a path (they memory-map or stream
// the file), so the input is written to a per-process file first, in
// /dev/shm when it exists to keep the file system out of the loop.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <unistd.h>

namespace forestinv::fuzz {

// Writes `data` to one file per process and `suffix` (".bag", ".las"; the
// readers choose by content, the suffix only matters for a dispatching
// reader) and returns its path.
inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& suffix) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/forestinv-fuzz-" + std::to_string(getpid()) + suffix;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

}  // namespace forestinv::fuzz
