#include "forestinv/report/canvas.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "forestinv/core/error.hpp"
#include "forestinv/io/png.hpp"

namespace forestinv::report {

namespace {

// Fractional pixel coordinates are passed to OpenCV as fixed point with this
// many fractional bits.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Point Fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * kScale)), static_cast<int>(std::lround(y * kScale))};
}

// OpenCV images are BGR.
cv::Scalar Bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

// cv::putText's scale that makes capitals `height_px` high (measured on "H").
double FontScale(double height_px) {
  int baseline = 0;
  const cv::Size unit = cv::getTextSize("H", kFont, 1.0, 1, &baseline);
  return height_px / unit.height;
}

int FontThickness(double height_px) { return std::max(1, static_cast<int>(std::lround(height_px / 10))); }

std::string Ascii(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if ((c & 0xC0) != 0x80) {
      out += '?';  // the first byte of a multi-byte UTF-8 character
    }
  }
  return out;
}

}  // namespace

bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

Rgb RgbImage::At(int x, int y) const {
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

struct Canvas::Impl {
  cv::Mat bgr;
};

Canvas::Canvas(int width_px, int height_px, Rgb background) : impl_(std::make_unique<Impl>()) {
  if (width_px <= 0 || height_px <= 0) {
    throw Error("canvas of " + std::to_string(width_px) + "x" + std::to_string(height_px) + " pixels");
  }
  impl_->bgr = cv::Mat(height_px, width_px, CV_8UC3, Bgr(background));
}
Canvas::~Canvas() = default;
Canvas::Canvas(Canvas&&) noexcept = default;
Canvas& Canvas::operator=(Canvas&&) noexcept = default;

int Canvas::Width() const { return impl_->bgr.cols; }
int Canvas::Height() const { return impl_->bgr.rows; }

void Canvas::Line(double x0, double y0, double x1, double y1, Rgb colour, int thickness) {
  cv::line(impl_->bgr, Fixed(x0, y0), Fixed(x1, y1), Bgr(colour), thickness, cv::LINE_AA, kShift);
}

void Canvas::Rect(double x0, double y0, double x1, double y1, Rgb colour, bool filled, int thickness) {
  if (filled) {
    // Whole pixels, so bars and boxes have crisp edges.
    const int c0 = static_cast<int>(std::lround(std::min(x0, x1))),
              c1 = static_cast<int>(std::lround(std::max(x0, x1)));
    const int r0 = static_cast<int>(std::lround(std::min(y0, y1))),
              r1 = static_cast<int>(std::lround(std::max(y0, y1)));
    cv::rectangle(impl_->bgr, cv::Point(c0, r0), cv::Point(c1, r1), Bgr(colour), cv::FILLED, cv::LINE_8);
  } else {
    cv::rectangle(impl_->bgr, Fixed(x0, y0), Fixed(x1, y1), Bgr(colour), thickness, cv::LINE_AA, kShift);
  }
}

void Canvas::Circle(double cx, double cy, double radius, Rgb colour, bool filled, int thickness) {
  cv::circle(impl_->bgr, Fixed(cx, cy), static_cast<int>(std::lround(radius * kScale)), Bgr(colour),
             filled ? cv::FILLED : thickness, cv::LINE_AA, kShift);
}

void Canvas::Polygon(const std::vector<double>& xy, Rgb colour, bool filled, int thickness) {
  std::vector<cv::Point> points;
  for (size_t i = 0; i + 1 < xy.size(); i += 2) points.push_back(Fixed(xy[i], xy[i + 1]));
  if (points.size() < 2) return;
  if (filled) {
    cv::fillPoly(impl_->bgr, std::vector<std::vector<cv::Point>>{points}, Bgr(colour), cv::LINE_AA, kShift);
  } else {
    cv::polylines(impl_->bgr, std::vector<std::vector<cv::Point>>{points}, true, Bgr(colour), thickness,
                  cv::LINE_AA, kShift);
  }
}

double Canvas::TextWidth(const std::string& text, double height_px) const {
  int baseline = 0;
  return cv::getTextSize(Ascii(text), kFont, FontScale(height_px), FontThickness(height_px), &baseline).width;
}

void Canvas::Text(const std::string& text, double x, double y, double height_px, Rgb colour, Align align) {
  const double w = TextWidth(text, height_px);
  const double left = align == Align::kLeft ? x : align == Align::kCentre ? x - w / 2 : x - w;
  cv::putText(impl_->bgr, Ascii(text),
              cv::Point(static_cast<int>(std::lround(left)), static_cast<int>(std::lround(y))), kFont,
              FontScale(height_px), Bgr(colour), FontThickness(height_px), cv::LINE_AA);
}

void Canvas::GreyImage(const std::vector<uint8_t>& grey, int grey_width, int grey_height, int x, int y, int w,
                       int h, Rgb nodata) {
  if (grey_width <= 0 || grey_height <= 0 || w <= 0 || h <= 0) return;
  if (grey.size() != static_cast<size_t>(grey_width) * grey_height) {
    throw Error("grey image of " + std::to_string(grey.size()) + " bytes for " + std::to_string(grey_width) +
                "x" + std::to_string(grey_height) + " pixels");
  }
  const cv::Mat src(grey_height, grey_width, CV_8UC1, const_cast<uint8_t*>(grey.data()));
  // Nodata pixels next to data take their brightest neighbour before the
  // bilinear scaling, so the edge of the data is not blended towards black.
  cv::Mat filled = src.clone(), grown;
  cv::dilate(src, grown, cv::Mat::ones(3, 3, CV_8U));
  grown.copyTo(filled, src == 0);
  cv::Mat scaled, mask;
  cv::resize(filled, scaled, cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  cv::resize(src, mask, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  cv::Mat bgr;
  cv::cvtColor(scaled, bgr, cv::COLOR_GRAY2BGR);
  bgr.setTo(Bgr(nodata), mask == 0);
  // Clip the target rectangle to the canvas.
  const cv::Rect target = cv::Rect(x, y, w, h) & cv::Rect(0, 0, Width(), Height());
  if (target.empty()) return;
  bgr(cv::Rect(target.x - x, target.y - y, target.width, target.height)).copyTo(impl_->bgr(target));
}

RgbImage Canvas::Image() const {
  RgbImage image;
  image.width = Width();
  image.height = Height();
  cv::Mat rgb;
  cv::cvtColor(impl_->bgr, rgb, cv::COLOR_BGR2RGB);
  image.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  return image;
}

std::vector<uint8_t> Canvas::Png() const { return EncodePng(Image()); }

std::vector<uint8_t> EncodePng(const RgbImage& image) {
  return io::EncodePng(image.width, image.height, 3, image.rgb, "image");
}

RgbImage DecodePng(const std::vector<uint8_t>& png) {
  RgbImage image;
  image.rgb = io::DecodePngRgb(png, &image.width, &image.height);
  return image;
}

}  // namespace forestinv::report
