#include "forestinv/sim/keep_out.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

TEST(KeepOutTest, DistancesToAnLShapedPath) {
  const KeepOutCorridor c({{0, 0}, {10, 0}, {10, 10}}, 1.0);
  EXPECT_DOUBLE_EQ(c.DistanceToPath(Eigen::Vector2d(5, 3)), 3.0);
  EXPECT_DOUBLE_EQ(c.DistanceToPath(Eigen::Vector2d(12, 5)), 2.0);
  EXPECT_DOUBLE_EQ(c.DistanceToPath(Eigen::Vector2d(-3, -4)), 5.0);
  // A segment crossing the path is at distance 0; a parallel one at its offset.
  EXPECT_DOUBLE_EQ(c.DistanceToPath(Eigen::Vector2d(3, -2), Eigen::Vector2d(3, 2)), 0.0);
  EXPECT_DOUBLE_EQ(c.DistanceToPath(Eigen::Vector2d(2, 4), Eigen::Vector2d(6, 4)), 4.0);
  EXPECT_TRUE(c.Blocks(Eigen::Vector2d(5, 1.5), 0.6));
  EXPECT_FALSE(c.Blocks(Eigen::Vector2d(5, 1.5), 0.4));
  EXPECT_TRUE(c.BlocksSegment(Eigen::Vector2d(3, -5), Eigen::Vector2d(3, 5), 0.0));
}

TEST(KeepOutTest, LongPathsAgreeWithBruteForce) {
  // A wiggly 2000-point path exercises the chunk bounding boxes.
  std::vector<Eigen::Vector2d> path;
  for (int i = 0; i < 2000; ++i) path.emplace_back(0.05 * i, 3 * std::sin(0.013 * i));
  const KeepOutCorridor c(path, 0.5);
  for (double x = -5; x < 105; x += 7.3) {
    for (double y = -6; y < 6; y += 1.1) {
      const Eigen::Vector2d p(x, y);
      double brute = 1e9;
      for (size_t i = 0; i + 1 < path.size(); ++i) {
        const Eigen::Vector2d ab = path[i + 1] - path[i];
        const double t = std::clamp((p - path[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        brute = std::min(brute, (path[i] + t * ab - p).norm());
      }
      EXPECT_NEAR(c.DistanceToPath(p), brute, 1e-12);
      EXPECT_EQ(c.Blocks(p, 0.3), brute < 0.8);
    }
  }
}

TEST(KeepOutTest, SinglePointAndEmptyPaths) {
  const KeepOutCorridor point({{1, 1}}, 2.0);
  EXPECT_DOUBLE_EQ(point.DistanceToPath(Eigen::Vector2d(4, 5)), 5.0);
  const KeepOutCorridor none;
  EXPECT_FALSE(none.Blocks(Eigen::Vector2d(0, 0), 100.0));
  EXPECT_TRUE(std::isinf(none.DistanceToPath(Eigen::Vector2d(0, 0))));
}

TEST(KeepOutTest, NegativeRadiusIsRejected) {
  EXPECT_THROW(KeepOutCorridor({{0, 0}}, -1.0), Error);
  try {
    KeepOutCorridor c({{0, 0}}, std::nan(""));
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("keep_out_radius_m"));
  }
}

}  // namespace
}  // namespace forestinv::sim
