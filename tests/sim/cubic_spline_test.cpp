#include "forestinv/sim/cubic_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// The unit circle sampled every 1/n of a turn, against the angle.
UniformCubicSpline<2> Circle(int n) {
  std::vector<Eigen::Vector2d> knots;
  for (int k = 0; k < n; ++k) {
    const double a = kTwoPi * k / n;
    knots.emplace_back(std::cos(a), std::sin(a));
  }
  return UniformCubicSpline<2>(knots, kTwoPi / n, true);
}

TEST(CubicSplineTest, InterpolatesItsKnots) {
  const std::vector<Eigen::Matrix<double, 1, 1>> y = {
      Eigen::Matrix<double, 1, 1>(1.0), Eigen::Matrix<double, 1, 1>(3.0),
      Eigen::Matrix<double, 1, 1>(-2.0), Eigen::Matrix<double, 1, 1>(0.5),
      Eigen::Matrix<double, 1, 1>(4.0)};
  for (bool closed : {false, true}) {
    const UniformCubicSpline<1> spline(y, 0.5, closed);
    for (size_t k = 0; k < y.size(); ++k) {
      EXPECT_NEAR(spline.Evaluate(0.5 * k).value(0), y[k](0), 1e-12) << "closed " << closed;
    }
  }
}

TEST(CubicSplineTest, PeriodicSplineApproximatesACircleAndWraps) {
  const UniformCubicSpline<2> circle = Circle(64);
  EXPECT_NEAR(circle.Length(), kTwoPi, 1e-12);
  for (double a = -1.0; a < 7.5; a += 0.0371) {
    const auto s = circle.Evaluate(a);
    // Cubic interpolation error scales as h⁴ (value), h³ (slope), h² (curvature).
    EXPECT_NEAR((s.value - Eigen::Vector2d(std::cos(a), std::sin(a))).norm(), 0, 1e-6);
    EXPECT_NEAR((s.d1 - Eigen::Vector2d(-std::sin(a), std::cos(a))).norm(), 0, 1e-4);
    EXPECT_NEAR((s.d2 + Eigen::Vector2d(std::cos(a), std::sin(a))).norm(), 0, 5e-3);
    const auto wrapped = circle.Evaluate(a + circle.Length());
    EXPECT_NEAR((wrapped.value - s.value).norm(), 0, 1e-12);
  }
}

TEST(CubicSplineTest, IsTwiceContinuouslyDifferentiableAcrossKnots) {
  const UniformCubicSpline<2> circle = Circle(10);
  const double h = circle.Spacing();
  for (int k = 0; k <= 10; ++k) {
    const auto left = circle.Evaluate(k * h - 1e-9);
    const auto right = circle.Evaluate(k * h + 1e-9);
    EXPECT_NEAR((left.value - right.value).norm(), 0, 1e-8);
    EXPECT_NEAR((left.d1 - right.d1).norm(), 0, 1e-8);
    EXPECT_NEAR((left.d2 - right.d2).norm(), 0, 1e-7);
  }
}

TEST(CubicSplineTest, DerivativesAreThoseOfTheValue) {
  std::vector<Eigen::Vector3d> knots;
  for (int k = 0; k < 12; ++k) knots.emplace_back(std::sin(k), k * 0.3, std::cos(2.0 * k));
  const UniformCubicSpline<3> spline(knots, 0.7, false);
  const double step = 1e-4;
  for (double u = 0.05; u < spline.Length(); u += 0.173) {
    const auto s = spline.Evaluate(u);
    const auto ahead = spline.Evaluate(u + step), behind = spline.Evaluate(u - step);
    EXPECT_NEAR(((ahead.value - behind.value) / (2 * step) - s.d1).norm(), 0, 1e-6);
    EXPECT_NEAR(((ahead.d1 - behind.d1) / (2 * step) - s.d2).norm(), 0, 1e-6);
  }
}

TEST(CubicSplineTest, NaturalSplineKeepsLinesAndContinuesStraight) {
  std::vector<Eigen::Vector2d> line;
  for (int k = 0; k < 6; ++k) line.emplace_back(1.0 + 2.0 * k, -0.5 * k);
  const UniformCubicSpline<2> spline(line, 1.0, false);
  EXPECT_DOUBLE_EQ(spline.Length(), 5.0);
  for (double u = -2.0; u < 8.0; u += 0.31) {
    const auto s = spline.Evaluate(u);
    EXPECT_NEAR((s.value - Eigen::Vector2d(1.0 + 2.0 * u, -0.5 * u)).norm(), 0, 1e-12) << u;
    EXPECT_NEAR((s.d1 - Eigen::Vector2d(2.0, -0.5)).norm(), 0, 1e-12);
    EXPECT_NEAR(s.d2.norm(), 0, 1e-12);
  }
  // A curved one: second derivative zero at the natural ends.
  std::vector<Eigen::Vector2d> curve;
  for (int k = 0; k < 8; ++k) curve.emplace_back(k, k * k * 0.1);
  const UniformCubicSpline<2> bent(curve, 1.0, false);
  EXPECT_NEAR(bent.Evaluate(0.0).d2.norm(), 0, 1e-12);
  EXPECT_NEAR(bent.Evaluate(7.0).d2.norm(), 0, 1e-9);
}

TEST(CubicSplineTest, RejectsTooFewValues) {
  const std::vector<Eigen::Vector2d> two = {{0, 0}, {1, 1}};
  EXPECT_THROW(UniformCubicSpline<2>(two, 1.0, true), Error);
  EXPECT_THROW(UniformCubicSpline<2>({{0, 0}}, 1.0, false), Error);
  EXPECT_THROW(UniformCubicSpline<2>(two, 0.0, false), Error);
  EXPECT_NO_THROW(UniformCubicSpline<2>(two, 1.0, false));
}

}  // namespace
}  // namespace forestinv::sim
