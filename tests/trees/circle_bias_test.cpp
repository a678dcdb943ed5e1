// The second-order bias of the geometric circle fit: the closed form on a
// full circle, growth on partial arcs, and degenerate inputs.
#include "forestinv/trees/circle_bias.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "trees/circle_test_points.hpp"

namespace forestinv::trees {
namespace {

using circle_testing::kPi;

std::vector<Eigen::Vector2d> EvenArc(double r, double span_deg, int n) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = span_deg * kPi / 180 * (i + 0.5) / n;
    pts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return pts;
}

// Full circle, n evenly spaced points: Δr = σ²/(2r)·(1 + 2/n), no centre shift.
TEST(CircleBiasTest, FullCircleClosedForm) {
  const double r = 0.1, s2 = 1e-4;
  const int n = 50;
  const CircleBias b = GeometricFitBias(EvenArc(r, 360, n), {0, 0}, r, s2);
  ASSERT_TRUE(b.valid);
  EXPECT_NEAR(b.radius_m, s2 / (2 * r) * (1 + 2.0 / n), 1e-12);
  EXPECT_NEAR(b.centre_m.norm(), 0, 1e-12);
}

// On a partial arc the centre is uncertain along the arc's tangent, which
// adds to the radius bias and shifts the centre outwards with it.
TEST(CircleBiasTest, GrowsOnPartialArcs) {
  const double r = 0.1, s2 = 1e-4;
  const double full = GeometricFitBias(EvenArc(r, 360, 60), {0, 0}, r, s2).radius_m;
  const CircleBias third = GeometricFitBias(EvenArc(r, 120, 60), {0, 0}, r, s2);
  ASSERT_TRUE(third.valid);
  EXPECT_GT(third.radius_m, 1.5 * full);
  // The arc is centred on 60°: the centre moves away from it, i.e. towards −(cos 60°, sin 60°).
  EXPECT_LT(third.centre_m.dot(Eigen::Vector2d(0.5, std::sqrt(3) / 2)), 0);
}

TEST(CircleBiasTest, DegenerateInputsAreInvalid) {
  EXPECT_FALSE(GeometricFitBias({{1, 0}, {0, 1}}, {0, 0}, 1, 1e-4).valid);
  EXPECT_FALSE(GeometricFitBias({{1, 0}, {1, 0}, {1, 0}}, {0, 0}, 1, 1e-4).valid);
  EXPECT_FALSE(GeometricFitBias(EvenArc(0.1, 360, 10), {0, 0}, 0, 1e-4).valid);
}

}  // namespace
}  // namespace forestinv::trees
