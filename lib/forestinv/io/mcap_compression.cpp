#include "forestinv/io/mcap_compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <cstring>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

bool IsKnownMcapCompression(const std::string& name) { return name.empty() || name == "zstd" || name == "lz4"; }

struct Decompressor::Impl {
  ZSTD_DCtx* zstd = nullptr;
  LZ4F_dctx* lz4 = nullptr;
};

Decompressor::Decompressor() : impl_(std::make_unique<Impl>()) {}

Decompressor::~Decompressor() {
  if (impl_->zstd) ZSTD_freeDCtx(impl_->zstd);
  if (impl_->lz4) LZ4F_freeDecompressionContext(impl_->lz4);
}

void Decompressor::Decompress(const std::string& compression, const uint8_t* in, size_t in_size, uint8_t* out,
                              size_t out_size, bool verify_checksum) {
  if (compression.empty()) {
    if (in_size != out_size) {
      throw Error("uncompressed records of " + std::to_string(in_size) + " bytes where the chunk declares " +
                  std::to_string(out_size));
    }
    std::memcpy(out, in, in_size);
    return;
  }
  if (compression == "zstd") {
    if (!impl_->zstd) impl_->zstd = ZSTD_createDCtx();
    const size_t n = ZSTD_decompressDCtx(impl_->zstd, out, out_size, in, in_size);
    if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != out_size) {
      throw Error("zstd data decompresses to " + std::to_string(n) + " bytes, not the declared " +
                  std::to_string(out_size));
    }
    return;
  }
  if (compression == "lz4") {
    if (!impl_->lz4) {
      const LZ4F_errorCode_t e = LZ4F_createDecompressionContext(&impl_->lz4, LZ4F_VERSION);
      if (LZ4F_isError(e)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(e));
    }
    LZ4F_resetDecompressionContext(impl_->lz4);
    LZ4F_decompressOptions_t options{};
    options.skipChecksums = verify_checksum ? 0 : 1;
    size_t done_in = 0, done_out = 0;
    // One frame; LZ4F_decompress returns 0 once the frame is complete.
    for (;;) {
      size_t src = in_size - done_in, dst = out_size - done_out;
      const size_t hint = LZ4F_decompress(impl_->lz4, out + done_out, &dst, in + done_in, &src, &options);
      if (LZ4F_isError(hint)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(hint));
      done_in += src;
      done_out += dst;
      if (hint == 0) break;
      if ((src == 0 && dst == 0) || done_in >= in_size) {
        throw Error("lz4 frame ends early (" + std::to_string(done_out) + " of " + std::to_string(out_size) +
                    " bytes)");
      }
    }
    if (done_out != out_size) {
      throw Error("lz4 data decompresses to " + std::to_string(done_out) + " bytes, not the declared " +
                  std::to_string(out_size));
    }
    return;
  }
  throw Error("unknown compression \"" + compression + "\" (MCAP defines none, zstd and lz4)");
}

uint64_t MaxDecompressedSize(const std::string& compression, uint64_t in_size) {
  constexpr uint64_t kSlack = 1 << 17;  // frame headers, a last partial block
  if (compression == "zstd") return in_size * ((uint64_t{128} << 10) / 4) + kSlack;
  if (compression == "lz4") return in_size * 255 + kSlack;
  return in_size;
}

std::vector<uint8_t> Decompressor::DecompressZstdFrame(const uint8_t* in, size_t in_size) {
  const unsigned long long size = ZSTD_getFrameContentSize(in, in_size);
  if (size == ZSTD_CONTENTSIZE_ERROR) throw Error("not zstd data");
  if (size == ZSTD_CONTENTSIZE_UNKNOWN) throw Error("zstd frame without its content size");
  if (size > MaxDecompressedSize("zstd", in_size)) {
    throw Error("zstd frame of " + std::to_string(in_size) + " bytes declares " + std::to_string(size) +
                " bytes of content, more than zstd can expand to");
  }
  std::vector<uint8_t> out(size);
  Decompress("zstd", in, in_size, out.data(), out.size());
  return out;
}

std::vector<uint8_t> Compress(const std::string& compression, const uint8_t* data, size_t size) {
  if (compression.empty()) return std::vector<uint8_t>(data, data + size);
  if (compression == "zstd") {
    std::vector<uint8_t> out(ZSTD_compressBound(size));
    // Level 1: rosbag2's default for speed; point clouds gain little from more.
    const size_t n = ZSTD_compress(out.data(), out.size(), data, size, 1);
    if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  if (compression == "lz4") {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof(prefs));
    prefs.frameInfo.contentSize = size;
    std::vector<uint8_t> out(LZ4F_compressFrameBound(size, &prefs));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &prefs);
    if (LZ4F_isError(n)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
    return out;
  }
  throw Error("unknown compression \"" + compression + "\" (choose none, zstd or lz4)");
}

}  // namespace forestinv::io
