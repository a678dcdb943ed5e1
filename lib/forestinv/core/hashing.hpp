#pragma once
// Content hashes and file fingerprints for the manifest's up-to-date rules.
#include <cstdint>
#include <string>

namespace forestinv {

// 64-bit non-cryptographic hash (word-wise multiply-xorshift), stable across
// runs and machines; used to detect change, not to resist tampering.
uint64_t HashBytes(const void* data, size_t size, uint64_t seed = 0);
uint64_t HashString(const std::string& s, uint64_t seed = 0);
std::string HashHex(uint64_t hash);  // 16 lowercase hex digits

struct Fingerprint {
  uint64_t size_bytes = 0;
  int64_t mtime_ns = 0;
  std::string head_tail_hash;  // hash of the first and last MiB (and the size)
  bool operator==(const Fingerprint& o) const {
    return size_bytes == o.size_bytes && mtime_ns == o.mtime_ns && head_tail_hash == o.head_tail_hash;
  }
  bool operator!=(const Fingerprint& o) const { return !(*this == o); }
};

// Fingerprint of a file, or of a folder (every regular file below it, by
// relative path). Throws Error naming the path when it does not exist.
Fingerprint FingerprintPath(const std::string& path);

}  // namespace forestinv
