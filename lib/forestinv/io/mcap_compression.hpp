#pragma once
// The chunk compressions MCAP defines: "" (none), "zstd" and "lz4" (the LZ4
// frame format, not raw blocks), through Debian's libzstd and liblz4. Also
// used for rosbag2's per-message and per-file zstd compression.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace forestinv::io {

// Whether `name` is "", "zstd" or "lz4".
bool IsKnownMcapCompression(const std::string& name);

// The most `in_size` bytes of "", "zstd" or "lz4" data can decompress to: a
// size declared beyond it is damage, checked before anything is allocated.
// zstd: a 128 KiB block from a 4-byte RLE block; lz4: 255 bytes per byte.
uint64_t MaxDecompressedSize(const std::string& compression, uint64_t in_size);

// Holds the decompression contexts so that a reader reuses them chunk after chunk.
class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  // Decompresses exactly `out_size` bytes. Throws Error (without a path; the
  // caller names the file and chunk) on an unknown compression, corrupt data
  // or a size that does not match. With verify_checksum false an lz4 frame's
  // checksums are neither computed nor checked (for a look at bytes that are
  // decompressed and checked again when they are read: bag_scanner.cpp).
  void Decompress(const std::string& compression, const uint8_t* in, size_t in_size, uint8_t* out,
                  size_t out_size, bool verify_checksum = true);
  // A zstd frame whose content size is in its header (rosbag2 writes those).
  std::vector<uint8_t> DecompressZstdFrame(const uint8_t* in, size_t in_size);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Compresses `size` bytes with "" (a copy), "zstd" or "lz4" (a frame with the
// content size set). Throws Error on an unknown compression.
std::vector<uint8_t> Compress(const std::string& compression, const uint8_t* data, size_t size);

}  // namespace forestinv::io
