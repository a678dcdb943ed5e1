#include "forestinv/segment/range_image.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

using forestinv::testing::ErrorOf;

RangeImageSpec Mid360() { return RangeImageSpec{}; }  // 32 x 512, -7..52 deg

TEST(RangeImageTest, PixelOfAPointIsItsElevationRowAndAzimuthColumn) {
  // Straight ahead at elevation 0: row floor((1 - 7/59) * 32) = 28, column 256
  // (azimuth 0 in the middle); +y (90° to the left) is column 128, −y column 384.
  const RangeImage im = ProjectPoints({{5, 0, 0}, {0, 4, 0}, {0, -3, 0}}, {}, {}, Mid360());
  EXPECT_EQ(im.pixel[0], 28 * 512 + 256);
  EXPECT_EQ(im.pixel[1], 28 * 512 + 128);
  EXPECT_EQ(im.pixel[2], 28 * 512 + 384);
  EXPECT_EQ(im.FilledPixels(), 3u);
  // Elevation 45°: row floor((1 - 52/59) * 32) = 3.
  const RangeImage up = ProjectPoints({{2, 0, 2}}, {}, {}, Mid360());
  EXPECT_EQ(up.pixel[0] / 512, 3);
}

TEST(RangeImageTest, NearestPointWinsAPixelAndFillsEveryChannel) {
  const RangeImage im = ProjectPoints({{10, 0, 0}, {5, -0.001f, 0}, {5, -0.001f, 0}}, {10, 20, 30}, {}, Mid360());
  ASSERT_EQ(im.pixel[0], im.pixel[1]);
  const int32_t px = im.pixel[0];
  EXPECT_EQ(im.winner[px], 1);  // nearer than point 0, and before its twin 2
  const size_t n = im.Pixels();
  EXPECT_FLOAT_EQ(im.channels[kChannelX * n + px], 5.0f);
  EXPECT_FLOAT_EQ(im.channels[kChannelRange * n + px], im.range_m[1]);
  EXPECT_FLOAT_EQ(im.channels[kChannelIntensity * n + px], 20.0f);
  EXPECT_FLOAT_EQ(im.channels[kChannelMask * n + px], 1.0f);
  EXPECT_FLOAT_EQ(im.channels[kChannelMask * n + px + 1], 0.0f);
  EXPECT_NEAR(im.range_m[0], 10.0f, 1e-6);
}

TEST(RangeImageTest, PointsOutsideTheBandShowNowhereButKeepANeighbourhood) {
  // Elevation −30° is below the MID360 band: nearest row (31), no pixel shown.
  const RangeImage im = ProjectPoints({{1.732f, 0, -1}, {0, 0, 0}}, {}, {}, Mid360());
  EXPECT_EQ(im.pixel[0] / 512, 31);
  EXPECT_EQ(im.FilledPixels(), 0u);
  EXPECT_EQ(im.pixel[1], -1);  // the origin has no direction
}

TEST(RangeImageTest, RingScannersTakeTheRowFromTheRing) {
  RangeImageSpec spec;
  spec.rows = 16;
  spec.cols = 1024;
  spec.rows_from_ring = true;
  const RangeImage im = ProjectPoints({{5, 0, -1}, {5, 0, 1}}, {}, {0, 15}, spec);
  EXPECT_EQ(im.pixel[0] / 1024, 15);  // ring 0, the lowest laser, is the bottom row
  EXPECT_EQ(im.pixel[1] / 1024, 0);
}

TEST(RangeImageTest, BadSpecsAndMismatchedFieldsAreErrors) {
  RangeImageSpec spec;
  spec.cols = 500;
  EXPECT_NE(ErrorOf([&] { ProjectPoints({{1, 0, 0}}, {}, {}, spec); }).find("cols"), std::string::npos);
  spec = RangeImageSpec{};
  spec.elevation_min_deg = 60;
  EXPECT_NE(ErrorOf([&] { ProjectPoints({{1, 0, 0}}, {}, {}, spec); }).find("elevation"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ProjectPoints({{1, 0, 0}}, {1, 2}, {}, Mid360()); }).find("intensity"), std::string::npos);
}

}  // namespace
}  // namespace forestinv::segment
