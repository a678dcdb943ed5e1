#include "forestinv/io/png.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

void WritePng(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3 && channels != 4) ||
      pixels.size() != static_cast<size_t>(width) * height * channels) {
    throw Error(path + ": cannot write a " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                std::to_string(channels) + " PNG from " + std::to_string(pixels.size()) + " bytes");
  }
  const int type = channels == 1 ? CV_8UC1 : channels == 3 ? CV_8UC3 : CV_8UC4;
  // OpenCV keeps colour images as BGR(A).
  cv::Mat image(height, width, type, const_cast<uint8_t*>(pixels.data()));
  cv::Mat stored = image;
  if (channels == 3) cv::cvtColor(image, stored, cv::COLOR_RGB2BGR);
  if (channels == 4) cv::cvtColor(image, stored, cv::COLOR_RGBA2BGRA);
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", stored, bytes)) throw Error(path + ": PNG encoding failed");
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw Error(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace forestinv::io
