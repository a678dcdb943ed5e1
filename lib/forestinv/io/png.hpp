#pragma once
// PNG images (the DEM hillshade, the report's charts and stem map) through
// libpng's simplified API.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

// PNG bytes of a row-major 8-bit image with 1 (grey), 3 (RGB) or 4 (RGBA)
// channels; the same pixels give the same bytes. Throws Error (naming `what`)
// when the sizes disagree.
std::vector<uint8_t> EncodePng(int width, int height, int channels, const std::vector<uint8_t>& pixels,
                               const std::string& what = "PNG");

// Decodes PNG bytes (any colour type or depth) to 8-bit RGB, alpha composited
// on black. Throws Error when they are not a PNG image.
std::vector<uint8_t> DecodePngRgb(const std::vector<uint8_t>& png, int* width, int* height);

// EncodePng written to `path` atomically (temporary file, then rename). Throws
// Error naming the path when the sizes disagree or the file cannot be written.
void WritePng(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& pixels);

}  // namespace forestinv::io
