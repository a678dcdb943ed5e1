#include "forestinv/segment/knn_backproject.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

// A trunk 5 m away hides a point of the bush 10 m behind it in the same
// pixel; the pixels around show the bush. The hidden point must take the
// bush's label, the trunk's point the trunk's.
TEST(KnnBackProjectTest, HiddenPointsTakeTheLabelOfTheirOwnDepth) {
  RangeImageSpec spec;
  spec.rows = 8;
  spec.cols = 64;
  spec.elevation_min_deg = -10;
  spec.elevation_max_deg = 10;
  // A column is 2π/64 of azimuth, increasing clockwise; points sit mid-column.
  auto at = [](float range, int column_offset) {
    const float az = -(static_cast<float>(column_offset) + 0.5f) * 2 * float(M_PI) / 64;
    return Eigen::Vector3f(range * std::cos(az), range * std::sin(az), 0);
  };
  std::vector<Eigen::Vector3f> xyz{at(5, 0), at(10, 0)};
  for (int dc : {-2, -1, 1, 2}) xyz.push_back(at(10, dc));  // the bush around
  const RangeImage im = ProjectPoints(xyz, {}, {}, spec);
  ASSERT_EQ(im.winner[im.pixel[0]], 0);
  ASSERT_EQ(im.FilledPixels(), 5u);
  std::vector<int8_t> cls(im.Pixels(), -1);
  std::vector<float> conf(im.Pixels(), 0);
  for (size_t px = 0; px < im.Pixels(); ++px) {
    if (im.winner[px] < 0) continue;
    cls[px] = im.winner[px] == 0 ? 1 : 2;  // trunk pixel 1, bush 2
    conf[px] = 0.9f;
  }
  const PointClasses out = BackProject(im, cls, conf, 4, BackProjectOptions{});
  EXPECT_EQ(out.cls[0], 1);
  EXPECT_EQ(out.cls[1], 2);
  for (size_t i = 2; i < xyz.size(); ++i) EXPECT_EQ(out.cls[i], 2);
  EXPECT_NEAR(out.confidence[1], 0.9f, 1e-6);
}

// Projects `xyz` on an 8 × 64 image, labels only the first point's pixel
// (class 3, `confidence`) and back-projects.
PointClasses OnlyTheFirstPixelLabelled(const std::vector<Eigen::Vector3f>& xyz, float confidence) {
  RangeImageSpec spec;
  spec.rows = 8;
  spec.cols = 64;
  const RangeImage im = ProjectPoints(xyz, {}, {}, spec);
  std::vector<int8_t> cls(im.Pixels(), -1);
  std::vector<float> conf(im.Pixels(), 0);
  cls[im.pixel[0]] = 3;
  conf[im.pixel[0]] = confidence;
  return BackProject(im, cls, conf, 4, BackProjectOptions{});
}

TEST(KnnBackProjectTest, APointWithNothingNearInRangeTakesTheNearestSurfaceTrustedLess) {
  // Three points in one pixel: the labelled winner at 5 m, others 15 m and 35 m behind it.
  const PointClasses out = OnlyTheFirstPixelLabelled({{5, 0, 0}, {20, 0, 0}, {40, 0, 0}}, 0.8f);
  EXPECT_EQ(out.cls[0], 3);
  EXPECT_NEAR(out.confidence[0], 0.8f, 1e-6);
  EXPECT_EQ(out.cls[1], 3);
  EXPECT_NEAR(out.confidence[1], 0.8f * 1.0f / 15.0f, 1e-6);  // 1 m cutoff over 15 m
  EXPECT_NEAR(out.confidence[2], 0.8f * 1.0f / 35.0f, 1e-6);
}

TEST(KnnBackProjectTest, APointWithNoLabelledPixelAroundGetsNoLabel) {
  // Two points 16 columns apart: only the first one's pixel is labelled.
  const float az = -16.5f * 2 * float(M_PI) / 64;
  const PointClasses out = OnlyTheFirstPixelLabelled({{5, 0, 0}, {5 * std::cos(az), 5 * std::sin(az), 0}}, 1.0f);
  EXPECT_EQ(out.cls[0], 3);
  EXPECT_EQ(out.cls[1], -1);
  EXPECT_EQ(out.confidence[1], 0.0f);
}

TEST(KnnBackProjectTest, BadInputsAreErrors) {
  const RangeImage im = ProjectPoints({{5, 0, 0}}, {}, {}, RangeImageSpec{});
  std::vector<int8_t> cls(im.Pixels(), 0);
  std::vector<float> conf(im.Pixels(), 1);
  BackProjectOptions even;
  even.window = 4;
  EXPECT_THROW(BackProject(im, cls, conf, 4, even), Error);
  EXPECT_THROW(BackProject(im, std::vector<int8_t>(3, 0), conf, 4, BackProjectOptions{}), Error);
}

}  // namespace
}  // namespace forestinv::segment
