// The second-order bias of the geometric circle fit: the closed form on a
// full circle, growth on partial arcs, and degenerate inputs.
#include "forestinv/trees/circle_bias.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// The general form with Σ = σ²·I is the isotropic one.
TEST(CircleBiasTest, CovarianceFormAgreesWithIsotropic) {
  const auto pts = EvenArc(0.12, 150, 40);
  const CircleBias iso = GeometricFitBias(pts, {0, 0}, 0.12, 1e-4);
  const CircleBias cov = GeometricFitBias(
      pts, {0, 0}, 0.12, std::vector<Eigen::Matrix2d>(pts.size(), 1e-4 * Eigen::Matrix2d::Identity()));
  ASSERT_TRUE(cov.valid);
  EXPECT_NEAR(cov.radius_m, iso.radius_m, 1e-15);
  EXPECT_NEAR((cov.centre_m - iso.centre_m).norm(), 0, 1e-15);
}

// Noise purely along the line of sight makes the fit too small (negative
// bias), unlike isotropic noise of the same radial variance.
TEST(CircleBiasTest, RangeNoiseBiasIsNegative) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 60; ++i) {
    const double x = 0.1 * (-1 + 2 * (i + 0.5) / 60);
    pts.emplace_back(x, -std::sqrt(0.01 - x * x));  // seen from far down −y
  }
  const Eigen::Matrix2d along_y = Eigen::Vector2d(0, 1) * Eigen::Vector2d(0, 1).transpose() * 1e-4;
  const CircleBias b = GeometricFitBias(pts, {0, 0}, 0.1, std::vector<Eigen::Matrix2d>(pts.size(), along_y));
  ASSERT_TRUE(b.valid);
  EXPECT_LT(b.radius_m, -0.001);
  EXPECT_GT(GeometricFitBias(pts, {0, 0}, 0.1, 1e-4).radius_m, 0);
}

// The noise model recovers what made the residuals: range noise (a) or
// isotropic noise (b), pooled over many slices.
TEST(CircleBiasTest, NoiseVariancesFromResiduals) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0, 0.01);
  for (bool range : {true, false}) {
    std::vector<SliceNoise> slices;
    for (int k = 0; k < 40; ++k) {
      std::vector<Eigen::Vector2d> pts;
      for (int i = 0; i < 100; ++i) {
        const double a = kPi * (1.0 + (i + 0.5) / 100);  // the lower half, facing −y
        const Eigen::Vector2d p(0.15 * std::cos(a), 0.15 * std::sin(a));
        pts.push_back(range ? Eigen::Vector2d(p.x(), p.y() + noise(rng))
                            : Eigen::Vector2d(p.x() + noise(rng), p.y() + noise(rng)));
      }
      slices.push_back(MeasureSliceNoise(pts, {0, 0}, 0.15, "range"));
    }
    std::vector<const SliceNoise*> ptr;
    for (const auto& s : slices) ptr.push_back(&s);
    const Eigen::Vector2d ab = FitNoiseVariances(ptr, 0);
    EXPECT_NEAR(slices[0].facing.y(), -1, 0.01);
    if (range) {
      EXPECT_NEAR(ab.x(), 1e-4, 0.15e-4);
      EXPECT_LT(ab.y(), 0.15e-4);
    } else {
      EXPECT_LT(ab.x(), 0.15e-4);
      EXPECT_NEAR(ab.y(), 1e-4, 0.15e-4);
    }
  }
}

TEST(CircleBiasTest, DegenerateInputsAreInvalid) {
  EXPECT_FALSE(GeometricFitBias({{1, 0}, {0, 1}}, {0, 0}, 1, 1e-4).valid);
  EXPECT_FALSE(GeometricFitBias({{1, 0}, {1, 0}, {1, 0}}, {0, 0}, 1, 1e-4).valid);
  EXPECT_FALSE(GeometricFitBias(EvenArc(0.1, 360, 10), {0, 0}, 0, 1e-4).valid);
}

}  // namespace
}  // namespace forestinv::trees
