// Ground plane, axis geometry, slicing and the axis estimate on synthetic stems.
#include "forestinv/trees/stem_axis_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "trees/stem_fit_test_points.hpp"

namespace forestinv::trees {
namespace {

using fit_testing::AddStem;
using fit_testing::kStemPi;
using fit_testing::SyntheticStem;

TEST(StemAxisFitTest, GroundPlaneRecoversTheSlope) {
  std::vector<Eigen::Vector3d> g;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < 200; ++i) {
    const double x = 500 + u(rng), y = 800 + u(rng);
    g.emplace_back(x, y, 12.0 + 0.36 * (x - 500) - 0.1 * (y - 800));
  }
  const GroundPlane plane = FitGroundPlane(g);
  EXPECT_NEAR(plane.slope.x(), 0.36, 1e-9);
  EXPECT_NEAR(plane.slope.y(), -0.1, 1e-9);
  EXPECT_NEAR(plane.ZAt({500, 800}), 12.0, 1e-9);
}

// Samples along a thin arc (a line on the ground) cannot give a slope: level, at their median.
TEST(StemAxisFitTest, GroundPlaneFromALineIsLevel) {
  std::vector<Eigen::Vector3d> g;
  for (int i = 0; i < 21; ++i) g.emplace_back(0.01 * i, 0.0, 3.0 + 0.5 * 0.01 * i);
  const GroundPlane plane = FitGroundPlane(g);
  EXPECT_EQ(plane.slope, Eigen::Vector2d::Zero());
  EXPECT_NEAR(plane.z0_m, 3.05, 1e-12);
  EXPECT_NEAR(FitGroundPlane({{1, 2, 3}}).ZAt({5, 5}), 3.0, 1e-12);
}

TEST(StemAxisFitTest, AxisFrameAndGroundIntersection) {
  const StemAxisLine a = StemAxisLine::Through({1, 2, 10}, {0.1, 0, -1});  // flipped to point up
  EXPECT_GT(a.direction.z(), 0);
  EXPECT_NEAR(a.direction.norm(), 1, 1e-12);
  EXPECT_NEAR(a.u.dot(a.direction), 0, 1e-12);
  EXPECT_NEAR(a.v.dot(a.direction), 0, 1e-12);
  EXPECT_NEAR(a.u.dot(a.v), 0, 1e-12);
  EXPECT_GT(a.u.x(), 0.99);
  EXPECT_NEAR(a.LeanDeg(), std::atan(0.1) * 180 / kStemPi, 1e-9);
  GroundPlane ground;
  ground.origin_xy = {1, 2};
  ground.z0_m = 9;
  ground.slope = {0.5, 0};
  const StemAxisLine g = a.OnGround(ground);
  EXPECT_NEAR(g.base_m.z(), ground.ZAt(g.base_m.head<2>()), 1e-12);
  EXPECT_NEAR((g.base_m - a.base_m).normalized().cross(a.direction).norm(), 0, 1e-12);  // on the same line
}

TEST(StemAxisFitTest, CutSliceIsPerpendicularToTheAxis) {
  const StemAxisLine a = StemAxisLine::Through({0, 0, 0}, {0, 0, 1});
  const std::vector<Eigen::Vector3d> pts{{0.1, 0, 1.28}, {0, 0.2, 1.34}, {0.1, 0.1, 1.36}, {0, 0, 0}};
  const auto s = CutSlice(pts, a, 1.3, 0.1);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR((s[0] - Eigen::Vector2d(0.1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((s[1] - Eigen::Vector2d(0, 0.2)).norm(), 0, 1e-12);
}

// A 12° stem on a 15° slope seen from one side, with a branch-like clutter
// line through the axis slices: the axis comes within a few tenths of a degree.
TEST(StemAxisFitTest, LeaningStemOnASlope) {
  SyntheticStem stem;
  stem.base_m = {30, 40, 5};
  stem.lean_deg = 12;
  stem.lean_azimuth_deg = 200;
  stem.visible_span_deg = 200;
  stem.noise_m = 0.008;
  stem.ground_slope = {0, std::tan(15 * kStemPi / 180)};
  std::mt19937_64 rng(2);
  PointCloud cloud;
  AddStem(stem, &rng, &cloud);
  std::vector<Eigen::Vector3d> pts = cloud.xyz, ground;
  for (size_t i = 0; i < cloud.size(); ++i) {
    ground.emplace_back(cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z() - cloud.Field("height_m")[i]);
  }
  for (int i = 0; i < 60; ++i)
    pts.push_back(stem.base_m + Eigen::Vector3d(0.3 + 0.01 * i, 0.2, 1.6 + 0.002 * i));
  const AxisFit fit = EstimateStemAxis(pts, FitGroundPlane(ground), config::FitDbhOptions(), 3);
  ASSERT_TRUE(fit.valid) << fit.reason;
  EXPECT_GE(fit.slices_used, 6);
  EXPECT_GT(fit.axis.direction.dot(stem.Direction()), std::cos(0.5 * kStemPi / 180));
  EXPECT_LT((fit.axis.base_m - stem.base_m).norm(), 0.02);
}

TEST(StemAxisFitTest, TooFewSlicesGiveAVerticalAxis) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 50; ++i) {
    const double a = 2 * kStemPi * i / 50;
    pts.emplace_back(0.2 * std::cos(a), 0.2 * std::sin(a), 1.3);  // one ring of points
  }
  const AxisFit fit = EstimateStemAxis(pts, FitGroundPlane({{0, 0, 0}}), config::FitDbhOptions(), 1);
  EXPECT_FALSE(fit.valid);
  EXPECT_EQ(fit.axis.direction, Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(fit.reason.empty());
}

TEST(StemAxisFitTest, MixSeedSpreads) {
  std::set<uint64_t> seeds;
  for (uint64_t s : {0ull, 1ull, 2ull}) {
    for (uint64_t v = 0; v < 100; ++v) seeds.insert(MixSeed(s, v));
  }
  EXPECT_EQ(seeds.size(), 300u);
  EXPECT_EQ(MixSeed(5, 7), MixSeed(5, 7));
}

}  // namespace
}  // namespace forestinv::trees
