#include "forestinv/dem/ground_outliers.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

namespace forestinv::dem {
namespace {

// A plane rising 20° towards the north-east.
double Slope20(double x, double y) { return std::tan(20 * M_PI / 180) * (x + y) / std::sqrt(2.0); }

struct Scene {
  std::vector<Eigen::Vector3d> points;
  size_t ground = 0, above = 0, below = 0;
};

// Ground on the 20° plane with 1 cm noise, one point per ~0.1 × 0.1 m (the
// density thinning leaves), then `above_share` of points 0.2–1.0 m above and
// `below_share` 0.6–1.0 m below, appended after the ground points.
Scene MakeScene(double above_share, double below_share, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 20.0), veg(0.2, 1.0), low(0.6, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  Scene s;
  s.ground = 40000;
  for (size_t i = 0; i < s.ground; ++i) {
    const double x = u(rng), y = u(rng);
    s.points.emplace_back(x, y, Slope20(x, y) + noise(rng));
  }
  s.above = static_cast<size_t>(above_share * s.ground);
  for (size_t i = 0; i < s.above; ++i) {
    const double x = u(rng), y = u(rng);
    s.points.emplace_back(x, y, Slope20(x, y) + veg(rng));
  }
  s.below = static_cast<size_t>(below_share * s.ground);
  for (size_t i = 0; i < s.below; ++i) {
    const double x = u(rng), y = u(rng);
    s.points.emplace_back(x, y, Slope20(x, y) - low(rng));
  }
  return s;
}

TEST(GroundOutliersTest, CleanGroundOnA20DegreeSlopeKeepsEveryPoint) {
  const Scene s = MakeScene(0, 0, 1);
  const GroundOutlierResult r = RejectGroundOutliers(s.points, config::DemOptions());
  // Plot edges included: a plane fit does not see the slope as a step.
  EXPECT_EQ(r.rejected_above, 0u);
  EXPECT_EQ(r.rejected_below, 0u);
  EXPECT_EQ(r.kept.size(), s.points.size());
}

TEST(GroundOutliersTest, VegetationAboveAndNoiseBelowAreRejected) {
  const Scene s = MakeScene(0.05, 0.01, 2);
  const GroundOutlierResult r = RejectGroundOutliers(s.points, config::DemOptions());
  EXPECT_EQ(r.rejected_above, s.above);
  EXPECT_EQ(r.rejected_below, s.below);
  ASSERT_EQ(r.kept.size(), s.ground);
  // What is kept is exactly the ground, in input order.
  for (size_t i = 0; i < s.ground; ++i) ASSERT_EQ(r.kept[i], s.points[i]);
}

TEST(GroundOutliersTest, AShrubPatchIsRejectedAsAWhole) {
  Scene s = MakeScene(0, 0, 3);
  // A 1.2 m wide shrub at (10, 10) labelled ground: every point inside it is
  // 0.3–0.5 m up, a third of the neighbourhood of its central points.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.6, 0.6), h(0.3, 0.5);
  size_t shrub = 0;
  while (shrub < 400) {
    const double dx = u(rng), dy = u(rng);
    if (dx * dx + dy * dy > 0.36) continue;
    s.points.emplace_back(10 + dx, 10 + dy, Slope20(10 + dx, 10 + dy) + h(rng));
    ++shrub;
  }
  const GroundOutlierResult r = RejectGroundOutliers(s.points, config::DemOptions());
  EXPECT_EQ(r.rejected_above, shrub);
  EXPECT_EQ(r.rejected_below, 0u);
}

TEST(GroundOutliersTest, IsolatedPointsAreKeptUnjudged) {
  const std::vector<Eigen::Vector3d> sparse{{0, 0, 0}, {5, 0, 3}, {0, 5, -2}, {0.5, 0, 1}};
  const GroundOutlierResult r = RejectGroundOutliers(sparse, config::DemOptions());
  EXPECT_EQ(r.unjudged, sparse.size());
  EXPECT_EQ(r.kept.size(), sparse.size());
}

TEST(GroundOutliersTest, VerdictsDoNotDependOnThreadCount) {
  const Scene s = MakeScene(0.05, 0.01, 5);
  GroundOutlierResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = RejectGroundOutliers(s.points, config::DemOptions());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = RejectGroundOutliers(s.points, config::DemOptions());
  }
  EXPECT_EQ(one.kept, two.kept);
  EXPECT_EQ(one.rejected_above, two.rejected_above);
}

}  // namespace
}  // namespace forestinv::dem
