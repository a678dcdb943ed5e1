#include "forestinv/core/hashing.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "forestinv/core/error.hpp"

namespace fs = std::filesystem;

namespace forestinv {
namespace {

constexpr uint64_t kMul = 0x9E3779B97F4A7C15ULL;

uint64_t Mix(uint64_t h) {
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return h;
}

int64_t MtimeNs(const fs::path& p) {
  const auto t = fs::last_write_time(p);
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

uint64_t HashHeadTail(const fs::path& p, uint64_t size) {
  constexpr uint64_t kBlock = 1 << 20;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error(p.string() + ": cannot open for reading");
  std::vector<char> buf(std::min(size, kBlock));
  in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
  uint64_t h = HashBytes(buf.data(), static_cast<size_t>(in.gcount()), size);
  if (size > kBlock) {
    const uint64_t tail = std::min(kBlock, size - kBlock);
    in.seekg(static_cast<std::streamoff>(size - tail));
    buf.resize(tail);
    in.read(buf.data(), static_cast<std::streamsize>(tail));
    h = HashBytes(buf.data(), static_cast<size_t>(in.gcount()), h);
  }
  return h;
}

}  // namespace

uint64_t HashBytes(const void* data, size_t size, uint64_t seed) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t h = Mix(seed ^ (size * kMul));
  size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    uint64_t w;
    std::memcpy(&w, bytes + i, 8);
    h = Mix(h ^ (w * kMul)) * kMul;
  }
  uint64_t rest = 0;
  if (size > i) std::memcpy(&rest, bytes + i, size - i);
  return Mix(h ^ (rest * kMul) ^ (size - i));
}

uint64_t HashString(const std::string& s, uint64_t seed) { return HashBytes(s.data(), s.size(), seed); }

std::string HashHex(uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

Fingerprint FingerprintPath(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (!fs::exists(p, ec)) throw Error(path + ": no such file or folder");
  Fingerprint fp;
  if (fs::is_directory(p)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(p)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    uint64_t h = 0;
    for (const auto& f : files) {
      const uint64_t size = fs::file_size(f);
      fp.size_bytes += size;
      fp.mtime_ns = std::max(fp.mtime_ns, MtimeNs(f));
      h = HashString(fs::relative(f, p).string(), h);
      h = HashBytes(&size, sizeof(size), h);
      h = HashBytes(nullptr, 0, HashHeadTail(f, size) ^ h);
    }
    fp.head_tail_hash = HashHex(h);
  } else {
    fp.size_bytes = fs::file_size(p);
    fp.mtime_ns = MtimeNs(p);
    fp.head_tail_hash = HashHex(HashHeadTail(p, fp.size_bytes));
  }
  return fp;
}

}  // namespace forestinv
