#pragma once
// Internal to the LAS codec (las_*.cpp); the public API is las.hpp. The byte
// layout shared by the header parser, the reader and the writer: little-endian
// access, record sizes and where the optional attributes of each point format
// sit (ASPRS LAS 1.4 R15, tables 3 and 7–17).
#include <cstddef>
#include <cstring>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::io::las {

// LAS is little-endian; on a little-endian host a memcpy is the whole decode.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the LAS codec assumes a little-endian host");

template <class T>
T Get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <class T>
void Put(char* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

inline constexpr int kHeaderSize14 = 375;
inline constexpr int kVlrHeaderSize = 54;
inline constexpr int kEvlrHeaderSize = 60;
inline constexpr int kDescriptorSize = 192;  // one Extra Bytes descriptor (LAS 1.4 R15 table 24)
// Bytes of the standard record of point formats 0–10.
inline constexpr int kStandardLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
// Reading in blocks of this size keeps memory flat and the syscalls few.
inline constexpr size_t kBlockBytes = size_t{4} << 20;

// Where the optional attributes sit in a record (-1: absent).
struct RecordLayout {
  bool extended = false;  // formats 6–10: 4-bit return numbers, classification in its own byte
  int gps_time = -1, rgb = -1, nir = -1;
};

inline RecordLayout LayoutOf(int format) {
  RecordLayout l;
  l.extended = format >= 6;
  if (format == 1 || format == 3 || format == 4 || format == 5) l.gps_time = 20;
  if (format >= 6) l.gps_time = 22;
  if (format == 2) l.rgb = 20;
  if (format == 3 || format == 5) l.rgb = 28;
  if (format == 7 || format == 8 || format == 10) l.rgb = 30;
  if (format == 8 || format == 10) l.nir = 36;
  return l;
}

[[noreturn]] inline void BadHeader(const std::string& path, const std::string& why) {
  throw Error(path + ": bad LAS header: " + why);
}

// A fixed-width text field, up to its first NUL.
inline std::string FixedString(const char* p, size_t n) { return std::string(p, strnlen(p, n)); }

}  // namespace forestinv::io::las
