#include "forestinv/io/png.hpp"

#include <png.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

std::vector<uint8_t> EncodePng(int width, int height, int channels, const std::vector<uint8_t>& pixels,
                               const std::string& what) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3 && channels != 4) ||
      pixels.size() != static_cast<size_t>(width) * height * channels) {
    throw Error(what + ": cannot write a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                std::to_string(channels) + " PNG from " + std::to_string(pixels.size()) + " bytes");
  }
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = channels == 1 ? PNG_FORMAT_GRAY : channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_RGBA;
  // One pass into a buffer of the largest size the image can take.
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(image);
  std::vector<uint8_t> bytes(size);
  if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, pixels.data(), 0, nullptr)) {
    const std::string why = image.message;
    png_image_free(&image);
    throw Error(what + ": PNG encoding failed (" + why + ")");
  }
  bytes.resize(size);
  bytes.shrink_to_fit();
  return bytes;
}

std::vector<uint8_t> DecodePngRgb(const std::vector<uint8_t>& png, int* width, int* height) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  const auto fail = [&](const std::string& why) {
    png_image_free(&image);
    return Error("not a PNG image (" + std::to_string(png.size()) + " bytes: " + why + ")");
  };
  if (png.empty() || !png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    throw fail(png.empty() ? "empty" : image.message);
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) throw fail(image.message);
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  return rgb;
}

void WritePng(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& pixels) {
  const std::vector<uint8_t> bytes = EncodePng(width, height, channels, pixels, path);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw Error(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace forestinv::io
