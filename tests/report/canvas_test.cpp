// Drawing lands on the expected pixels, and PNG bytes decode back to them.
#include "forestinv/report/canvas.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"

namespace forestinv::report {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kBlue{0, 0, 255};

TEST(CanvasTest, ShapesLandWhereDrawn) {
  Canvas c(60, 40, kWhite);
  EXPECT_EQ(c.Width(), 60);
  EXPECT_EQ(c.Height(), 40);
  c.Rect(10, 5, 20, 15, kRed, true);
  c.Circle(45, 25, 6, kBlue, true);
  const RgbImage im = c.Image();
  EXPECT_EQ(im.At(15, 10), kRed);    // inside the rectangle (x, y)
  EXPECT_EQ(im.At(10, 5), kRed);     // its corner pixel
  EXPECT_EQ(im.At(21, 10), kWhite);  // beside it
  EXPECT_EQ(im.At(45, 25), kBlue);   // the circle's centre
  EXPECT_EQ(im.At(45, 21), kBlue);   // 4 px up, inside r = 6
  EXPECT_EQ(im.At(45, 33), kWhite);  // 8 px down, outside
  EXPECT_EQ(im.At(0, 0), kWhite);
}

TEST(CanvasTest, PngRoundTrip) {
  Canvas c(33, 17, Rgb{10, 20, 30});
  c.Line(0, 0, 32, 16, Rgb{200, 100, 50}, 2);
  c.Text("DBH 12.5 cm", 2, 14, 8, kRed);
  const std::vector<uint8_t> png = c.Png();
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  EXPECT_EQ(png[3], 'G');
  const RgbImage back = DecodePng(png);
  EXPECT_EQ(back.width, 33);
  EXPECT_EQ(back.height, 17);
  EXPECT_EQ(back.rgb, c.Image().rgb);  // lossless
  EXPECT_EQ(c.Png(), png);             // deterministic
}

TEST(CanvasTest, TextMakesInkAndHasAWidth) {
  Canvas c(200, 30, kWhite);
  c.Text("Lorey 21.7 m", 5, 20, 12, Rgb{0, 0, 0});
  const RgbImage im = c.Image();
  int ink = 0;
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 200; ++x) ink += im.At(x, y).r < 128;
  }
  EXPECT_GT(ink, 50);
  EXPECT_GT(c.TextWidth("Lorey 21.7 m", 12), c.TextWidth("Lorey", 12));
  EXPECT_NEAR(c.TextWidth("ab", 24), 2 * c.TextWidth("ab", 12), 0.2 * c.TextWidth("ab", 24));
  // Non-ASCII text draws as '?' rather than failing.
  EXPECT_EQ(c.TextWidth("\xc2\xb0", 12), c.TextWidth("?", 12));
}

TEST(CanvasTest, GreyImageScalesAndMarksNodata) {
  // 2 × 2 grey image, the top-left pixel nodata, scaled into a 20 × 20 box at (5, 5).
  Canvas c(40, 40, kWhite);
  c.GreyImage({0, 100, 200, 200}, 2, 2, 5, 5, 20, 20, kBlue);
  const RgbImage im = c.Image();
  EXPECT_EQ(im.At(7, 7), kBlue);                   // in the nodata quarter
  EXPECT_EQ(im.At(2, 2), kWhite);                  // outside the box
  EXPECT_EQ(im.At(20, 22), (Rgb{200, 200, 200}));  // bottom row, uniform
  EXPECT_THROW(c.GreyImage({1, 2, 3}, 2, 2, 0, 0, 4, 4, kBlue), Error);
}

TEST(CanvasTest, NodataDoesNotDarkenTheEdgeOfTheData) {
  // Left pixel nodata, right 200: scaled ×10, the right half is 200 to its
  // edge (a plain bilinear scaling would blend it towards 0 there).
  Canvas c(20, 10, kWhite);
  c.GreyImage({0, 200}, 2, 1, 0, 0, 20, 10, kBlue);
  const RgbImage im = c.Image();
  EXPECT_EQ(im.At(9, 5), kBlue);
  EXPECT_EQ(im.At(10, 5), (Rgb{200, 200, 200}));
  EXPECT_EQ(im.At(19, 5), (Rgb{200, 200, 200}));
}

TEST(CanvasTest, BadInputThrows) {
  EXPECT_THROW(Canvas(0, 10, kWhite), Error);
  EXPECT_THROW(DecodePng({1, 2, 3}), Error);
  EXPECT_THROW(DecodePng({}), Error);
  EXPECT_THROW(EncodePng(RgbImage{2, 2, {1, 2, 3}}), Error);
}

}  // namespace
}  // namespace forestinv::report
