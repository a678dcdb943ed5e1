#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32()), the
// checksum MCAP stores for chunks and the summary section.
#include <cstddef>
#include <cstdint>

namespace forestinv::io {

// Continues `crc` (0 to start) over `size` bytes.
uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace forestinv::io
