#pragma once
// A small drawing surface for the report's charts, over OpenCV's drawing
// functions, and PNG in and out. The charts are PNG rather than SVG: the stem
// map lies over the DEM hillshade, a raster in any case; a PNG looks the same
// in every browser, spreadsheet and document it is pasted into; and the
// report stays one self-contained file with data: URIs. Drawing is
// deterministic (no fonts from the system: OpenCV's built-in Hershey vector
// font, ASCII only), so the same inputs give the same bytes.
//
// Coordinates are pixels, x right, y down, (0, 0) the top-left pixel's centre;
// fractional coordinates are drawn anti-aliased at 1/16 pixel.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace forestinv::report {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
};
bool operator==(const Rgb& a, const Rgb& b);

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, 3 bytes a pixel
  Rgb At(int x, int y) const;
};

enum class Align { kLeft, kCentre, kRight };

class Canvas {
 public:
  Canvas(int width_px, int height_px, Rgb background);
  ~Canvas();
  Canvas(Canvas&&) noexcept;
  Canvas& operator=(Canvas&&) noexcept;

  int Width() const;
  int Height() const;
  void Line(double x0, double y0, double x1, double y1, Rgb colour, int thickness = 1);
  // Axis-aligned rectangle with corners (x0, y0) and (x1, y1).
  void Rect(double x0, double y0, double x1, double y1, Rgb colour, bool filled, int thickness = 1);
  void Circle(double cx, double cy, double radius, Rgb colour, bool filled, int thickness = 1);
  // A closed polygon through xy = x0, y0, x1, y1, ...
  void Polygon(const std::vector<double>& xy, Rgb colour, bool filled, int thickness = 1);
  // Text with its baseline at y, its left end, centre or right end at x;
  // `height_px` is the height of a capital letter. Characters outside ASCII
  // are drawn as '?'.
  void Text(const std::string& text, double x, double y, double height_px, Rgb colour,
            Align align = Align::kLeft);
  // Width of Text(text, ..., height_px) in pixels.
  double TextWidth(const std::string& text, double height_px) const;
  // A grey image (row-major, 1 byte a pixel) scaled bilinearly into the
  // rectangle [x, x + w) × [y, y + h) of whole pixels; pixels that are 0
  // (nodata) in the nearest source pixel are painted `nodata`.
  void GreyImage(const std::vector<uint8_t>& grey, int grey_width, int grey_height, int x, int y, int w,
                 int h, Rgb nodata);
  RgbImage Image() const;
  std::vector<uint8_t> Png() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// PNG bytes of an image (libpng's defaults; the same image, the same bytes).
std::vector<uint8_t> EncodePng(const RgbImage& image);
// Decodes PNG bytes to RGB; throws Error when they are not an image.
RgbImage DecodePng(const std::vector<uint8_t>& png);

}  // namespace forestinv::report
