// RANSAC over three-point circles: the minimal solver, inlier selection,
// heavy clutter, radius limits, early stopping and determinism.
#include "forestinv/trees/ransac_circle.hpp"

#include <gtest/gtest.h>

#include <random>

#include "trees/circle_test_points.hpp"

namespace forestinv::trees {
namespace {

using circle_testing::NoisyArc;

TEST(RansacCircleTest, CircleThroughThreePoints) {
  Eigen::Vector2d c;
  double r = 0;
  ASSERT_TRUE(CircleThroughThreePoints({1, 0}, {0, 1}, {-1, 0}, &c, &r));
  EXPECT_NEAR(c.norm(), 0, 1e-12);
  EXPECT_NEAR(r, 1, 1e-12);
  ASSERT_TRUE(CircleThroughThreePoints({5.3, 2}, {5, 2.3}, {4.7, 2}, &c, &r));
  EXPECT_NEAR(c.x(), 5, 1e-12);
  EXPECT_NEAR(c.y(), 2, 1e-12);
  EXPECT_NEAR(r, 0.3, 1e-12);
  EXPECT_FALSE(CircleThroughThreePoints({0, 0}, {1, 1}, {2, 2}, &c, &r));
  EXPECT_FALSE(CircleThroughThreePoints({0, 0}, {0, 0}, {2, 2}, &c, &r));
}

TEST(RansacCircleTest, InliersWithinThreshold) {
  const std::vector<Eigen::Vector2d> pts{{1, 0}, {1.02, 0}, {0, 1.04}, {0.5, 0}, {-0.99, 0}};
  EXPECT_EQ(CircleInliers(pts, {0, 0}, 1.0, 0.025), (std::vector<int>{0, 1, 4}));
}

// Half of the points are clutter: the stem is still found, its inliers are
// the stem points, and the clutter is left out.
TEST(RansacCircleTest, FindsTheStemAmongHalfClutter) {
  std::mt19937_64 rng(3);
  auto pts = NoisyArc({1, 1}, 0.18, 0, 180, 60, 0.005, &rng);
  std::uniform_real_distribution<double> u(0.3, 1.7);
  for (int i = 0; i < 60; ++i) pts.emplace_back(u(rng), u(rng));
  const RansacCircle found = FindCircleRansac(pts, config::FitDbhOptions(), 1);
  ASSERT_TRUE(found.found);
  // A three-point circle is only as good as its points: within the inlier
  // threshold of the truth (the refinement that follows does the rest).
  EXPECT_NEAR(found.radius_m, 0.18, 0.025);
  EXPECT_NEAR((found.centre_m - Eigen::Vector2d(1, 1)).norm(), 0, 0.025);
  int stem = 0;
  for (int i : found.inliers) stem += i < 60 ? 1 : 0;
  EXPECT_GE(stem, 57);
  EXPECT_LE(static_cast<int>(found.inliers.size()) - stem, 6);
}

TEST(RansacCircleTest, RespectsRadiusLimits) {
  std::mt19937_64 rng(4);
  const auto pts = NoisyArc({0, 0}, 1.5, 0, 360, 50, 0.002, &rng);        // a 3 m "stem"
  EXPECT_FALSE(FindCircleRansac(pts, config::FitDbhOptions(), 1).found);  // max_radius_m 1
  config::FitDbhOptions wide;
  wide.max_radius_m = 2.0;
  EXPECT_TRUE(FindCircleRansac(pts, wide, 1).found);
}

// Clean data stops after the minimum number of hypotheses; a budget of one
// hypothesis is honoured.
TEST(RansacCircleTest, StopsEarlyOnCleanDataAndHonoursTheBudget) {
  std::mt19937_64 rng(5);
  const auto pts = NoisyArc({0, 0}, 0.2, 0, 360, 100, 0.002, &rng);
  const RansacCircle clean = FindCircleRansac(pts, config::FitDbhOptions(), 1);
  EXPECT_TRUE(clean.found);
  EXPECT_LT(clean.hypotheses, 60);
  config::FitDbhOptions one;
  one.ransac_iterations = 1;
  EXPECT_EQ(FindCircleRansac(pts, one, 1).hypotheses, 1);
}

TEST(RansacCircleTest, DeterministicInTheSeed) {
  std::mt19937_64 rng(6);
  auto pts = NoisyArc({0, 0}, 0.2, 0, 140, 40, 0.01, &rng);
  for (int i = 0; i < 30; ++i) pts.emplace_back(0.01 * i, 0.3 - 0.02 * i);
  const config::FitDbhOptions options;
  const RansacCircle a = FindCircleRansac(pts, options, 11), b = FindCircleRansac(pts, options, 11);
  EXPECT_EQ(a.centre_m, b.centre_m);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.hypotheses, b.hypotheses);
  EXPECT_FALSE(FindCircleRansac({{0, 0}, {1, 0}}, options, 1).found);
}

}  // namespace
}  // namespace forestinv::trees
