#pragma once
// OMG CDR as ROS 2 serializes messages (XCDR1, "plain CDR"): a 4-byte
// encapsulation header (0x00 0x00 big-endian, 0x00 0x01 little-endian, then
// two option bytes), then each primitive aligned to its own size (8 at most)
// counted from the end of that header, strings as a uint32 length including
// the terminating NUL, sequences as a uint32 element count. Fixed arrays have
// no count. DDS-XTypes 1.3, section 7.4.3.
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

inline constexpr size_t kCdrHeaderSize = 4;

class CdrReader {
 public:
  // Throws Error when the header is missing or names another encoding
  // (parameter lists, XCDR2), which sensor_msgs never use.
  CdrReader(const uint8_t* data, size_t size) : data_(data), size_(size) {
    if (size < kCdrHeaderSize) throw Error("CDR message of " + std::to_string(size) + " bytes has no header");
    if (data[0] != 0 || data[1] > 1) {
      throw Error("not plain CDR (encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) + ")");
    }
    big_endian_ = data[1] == 0;
    pos_ = kCdrHeaderSize;
  }

  bool big_endian() const { return big_endian_; }

  template <class T>
  T Read() {
    static_assert(std::is_arithmetic_v<T>, "primitives only");
    Align(sizeof(T));
    T v;
    std::memcpy(&v, Take(sizeof(T)), sizeof(T));
    if (big_endian_ && sizeof(T) > 1) v = Swap(v);
    return v;
  }
  // A uint32 count (strings: bytes incl. NUL; sequences: elements).
  uint32_t Count() { return Read<uint32_t>(); }
  std::string String() {
    const uint32_t n = Count();
    if (n == 0) return std::string();  // some writers emit 0 for an empty string
    const uint8_t* s = Take(n);
    return std::string(reinterpret_cast<const char*>(s), n - 1);
  }
  // `n` raw bytes (a uint8[] payload), in place.
  const uint8_t* Bytes(size_t n) { return Take(n); }
  void Align(size_t n) {
    const size_t rel = pos_ - kCdrHeaderSize;
    const size_t pad = (n - rel % n) % n;
    Take(pad);
  }
  size_t Offset() const { return pos_; }

 private:
  template <class T>
  static T Swap(T v) {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  const uint8_t* Take(size_t n) {
    if (n > size_ - pos_) {
      throw Error("message cut short (" + std::to_string(n) + " bytes needed at offset " + std::to_string(pos_) +
                  " of " + std::to_string(size_) + ")");
    }
    const uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  bool big_endian_ = false;
};

class CdrWriter {
 public:
  explicit CdrWriter(bool big_endian = false) : big_endian_(big_endian) {
    buf_ = {0, uint8_t(big_endian ? 0 : 1), 0, 0};
  }
  template <class T>
  void Write(T v) {
    static_assert(std::is_arithmetic_v<T>, "primitives only");
    Align(sizeof(T));
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_endian_) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    buf_.insert(buf_.end(), b, b + sizeof(T));
  }
  void String(const std::string& s) {
    Write<uint32_t>(uint32_t(s.size() + 1));
    buf_.insert(buf_.end(), s.begin(), s.end());
    buf_.push_back(0);
  }
  void Bytes(const uint8_t* p, size_t n) { buf_.insert(buf_.end(), p, p + n); }
  void Align(size_t n) {
    const size_t rel = buf_.size() - kCdrHeaderSize;
    buf_.resize(buf_.size() + (n - rel % n) % n, 0);
  }
  std::vector<uint8_t>& bytes() { return buf_; }

 private:
  bool big_endian_;
  std::vector<uint8_t> buf_;
};

}  // namespace forestinv::io
