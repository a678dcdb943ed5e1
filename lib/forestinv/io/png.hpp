#pragma once
// PNG images (previews: the DEM hillshade), written with OpenCV's codec.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

// Writes a row-major 8-bit image with 1 (grey), 3 (RGB) or 4 (RGBA) channels,
// atomically (temporary file, then rename). Throws Error naming the path when
// the sizes disagree or the file cannot be written.
void WritePng(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& pixels);

}  // namespace forestinv::io
