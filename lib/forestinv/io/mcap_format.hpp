#pragma once
// The MCAP container format (https://mcap.dev/spec, major version 0): magic,
// record opcodes and a bounds-checked little-endian cursor over record bytes.
// Shared by the reader and the writer; nothing here touches a file.
#include <cstdint>
#include <cstring>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::io::mcap {

// 0x89 "MCAP" '0' "\r\n": starts and ends every MCAP file.
inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
inline constexpr size_t kMagicSize = sizeof(kMagic);
// A record is <opcode uint8><content length uint64><content>.
inline constexpr size_t kRecordPrefix = 9;
// Footer content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr size_t kFooterContent = 20;
// The fixed part of a Message record's content: channel u16, sequence u32,
// log_time u64, publish_time u64; the message data is the rest.
inline constexpr size_t kMessageFixed = 22;

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Reads MCAP's little-endian primitives, strings (u32 length + bytes) and
// byte arrays from [begin, end). Running past the end throws Error("... cut
// short"); callers prefix the file and record.
class Cursor {
 public:
  Cursor(const uint8_t* begin, const uint8_t* end) : begin_(begin), p_(begin), end_(end) {}
  Cursor(const uint8_t* begin, size_t size) : Cursor(begin, begin + size) {}

  uint8_t U8() { return Fixed<uint8_t>(); }
  uint16_t U16() { return Fixed<uint16_t>(); }
  uint32_t U32() { return Fixed<uint32_t>(); }
  uint64_t U64() { return Fixed<uint64_t>(); }
  std::string String() {
    const uint32_t n = U32();
    const uint8_t* s = Take(n);
    return std::string(reinterpret_cast<const char*>(s), n);
  }
  const uint8_t* Take(uint64_t n) {
    if (n > uint64_t(end_ - p_)) {
      throw Error("cut short (" + std::to_string(n) + " bytes needed at offset " +
                  std::to_string(p_ - begin_) + ", " + std::to_string(end_ - p_) + " left)");
    }
    const uint8_t* at = p_;
    p_ += n;
    return at;
  }
  size_t Remaining() const { return size_t(end_ - p_); }
  size_t Offset() const { return size_t(p_ - begin_); }
  const uint8_t* Here() const { return p_; }

 private:
  // MCAP is little-endian on disk, as is every host forestinv builds on.
  template <class T>
  T Fixed() {
    T v;
    std::memcpy(&v, Take(sizeof(T)), sizeof(T));
    return v;
  }
  const uint8_t* begin_;
  const uint8_t* p_;
  const uint8_t* end_;
};

}  // namespace forestinv::io::mcap
