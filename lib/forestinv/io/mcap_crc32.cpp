// Slicing-by-16 (the slicing-by-N method of Kounavis & Berry, "A Systematic
// Approach to Building High Performance Software-Based CRC Generators", 2005):
// sixteen independent table lookups per 16 bytes instead of a dependent chain
// of one per byte, so checking a chunk stays well above disk speed.
#include "forestinv/io/mcap_crc32.hpp"

#include <array>
#include <cstring>

namespace forestinv::io {
namespace {

using Tables = std::array<std::array<uint32_t, 256>, 16>;

Tables MakeTables() {
  Tables t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (uint32_t i = 0; i < 256; ++i) {
    for (int s = 1; s < 16; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
  return t;
}

const Tables& CrcTables() {
  static const Tables tables = MakeTables();
  return tables;
}

}  // namespace

uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc) {
  const Tables& t = CrcTables();
  uint32_t c = ~crc;
  while (size >= 16) {
    uint32_t w[4];
    std::memcpy(w, data, 16);
    w[0] ^= c;  // little-endian host
    c = t[15][w[0] & 0xFF] ^ t[14][(w[0] >> 8) & 0xFF] ^ t[13][(w[0] >> 16) & 0xFF] ^ t[12][w[0] >> 24] ^
        t[11][w[1] & 0xFF] ^ t[10][(w[1] >> 8) & 0xFF] ^ t[9][(w[1] >> 16) & 0xFF] ^ t[8][w[1] >> 24] ^
        t[7][w[2] & 0xFF] ^ t[6][(w[2] >> 8) & 0xFF] ^ t[5][(w[2] >> 16) & 0xFF] ^ t[4][w[2] >> 24] ^
        t[3][w[3] & 0xFF] ^ t[2][(w[3] >> 8) & 0xFF] ^ t[1][(w[3] >> 16) & 0xFF] ^ t[0][w[3] >> 24];
    data += 16;
    size -= 16;
  }
  while (size-- > 0) c = t[0][(c ^ *data++) & 0xFF] ^ (c >> 8);
  return ~c;
}

}  // namespace forestinv::io
