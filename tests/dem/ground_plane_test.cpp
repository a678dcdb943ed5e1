#include "forestinv/dem/ground_plane.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace forestinv::dem {
namespace {

std::vector<Eigen::Vector3d> PlaneOffsets(size_t n, double gx, double gy, double h, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) {
    const double x = u(rng), y = u(rng);
    q = {x, y, h + gx * x + gy * y};
  }
  return p;
}

TEST(GroundPlaneTest, TrimmedPlaneRecoversAPlaneDespiteRaisedAndLoweredPoints) {
  auto p = PlaneOffsets(200, 0.36, -0.2, 0.5, 1);
  // A fifth of the points 0.3–1.0 m up (a shrub), a few 0.8 m down.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> up(0.3, 1.0);
  for (size_t i = 0; i < 40; ++i) p[i].z() += up(rng);
  for (size_t i = 40; i < 44; ++i) p[i].z() -= 0.8;
  const PlaneFit fit = FitTrimmedPlane(p, 0.15, 0.5);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.height_m, 0.5, 1e-9);
  EXPECT_NEAR(fit.gradient.x(), 0.36, 1e-9);
  EXPECT_NEAR(fit.gradient.y(), -0.2, 1e-9);
  EXPECT_EQ(fit.inliers, 156u);
  // Untrimmed, the same points give a visibly wrong plane: the trimming matters.
  const PlaneFit plain = FitTrimmedPlane(p, 100, 100);
  EXPECT_GT(std::abs(plain.height_m - 0.5), 0.05);
}

TEST(GroundPlaneTest, TooFewOrCollinearPointsGiveNoPlane) {
  EXPECT_FALSE(FitTrimmedPlane({}, 0.15, 0.5).ok);
  EXPECT_FALSE(FitTrimmedPlane({{0, 0, 0}, {1, 0, 0}}, 0.15, 0.5).ok);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.emplace_back(0.1 * i, 0.2 * i, 0.05 * i);
  EXPECT_FALSE(FitTrimmedPlane(line, 0.15, 0.5).ok);
}

TEST(GroundPlaneTest, SlopeGridGivesTheRegionalSlopeEvenNextToARaisedCluster) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  const double g = std::tan(20 * M_PI / 180);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20000; ++i) {
    const double x = u(rng), y = u(rng);
    points.emplace_back(x, y, g * y);
  }
  // A 1 m wide raised block at (10, 10): within the 3 m window, a small minority.
  for (int i = 0; i < 300; ++i) {
    const double x = 9.5 + u(rng) / 20, y = 9.5 + u(rng) / 20;
    points.emplace_back(x, y, g * y + 0.4);
  }
  const GroundSlopeGrid grid(points, 1.0, 3.0, 0.15, 0.5);
  for (double x : {1.0, 8.7, 10.2, 19.5}) {
    for (double y : {0.5, 9.9, 18.0}) {
      const Eigen::Vector2d s = grid.At(x, y);
      EXPECT_NEAR(s.x(), 0.0, 1e-6) << x << ", " << y;
      EXPECT_NEAR(s.y(), g, 1e-6) << x << ", " << y;
    }
  }
  EXPECT_EQ(grid.At(-5, 5), Eigen::Vector2d::Zero());
  EXPECT_EQ(grid.At(5, 25), Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace forestinv::dem
