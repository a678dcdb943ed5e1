// Taubin's and Kåsa's algebraic circle fits: exact on exact data, Kåsa's
// shrinkage on partial arcs, degenerate inputs, georeferenced coordinates.
#include "forestinv/trees/algebraic_circle.hpp"

#include <gtest/gtest.h>

#include <random>

#include "trees/circle_test_points.hpp"

namespace forestinv::trees {
namespace {

using circle_testing::NoisyArc;

TEST(AlgebraicCircleTest, ExactArcIsRecoveredByBoth) {
  std::mt19937_64 rng(1);
  const auto pts = NoisyArc({-3.0, 7.0}, 0.22, 40, 90, 25, 0.0, &rng);
  for (const CircleFit& fit : {FitCircleTaubin(pts), FitCircleKasa(pts)}) {
    ASSERT_TRUE(fit.converged);
    EXPECT_NEAR(fit.centre_m.x(), -3.0, 1e-9);
    EXPECT_NEAR(fit.centre_m.y(), 7.0, 1e-9);
    EXPECT_NEAR(fit.radius_m, 0.22, 1e-9);
    EXPECT_LT(fit.rmse_m, 1e-9);
    EXPECT_EQ(fit.num_points, 25);
    EXPECT_EQ(fit.num_inliers, 25);
    EXPECT_NEAR(fit.arc_coverage_deg, 90, 10);
  }
}

// UTM-sized coordinates: normalisation keeps sub-micrometre precision.
TEST(AlgebraicCircleTest, GeoreferencedCoordinatesKeepPrecision) {
  std::mt19937_64 rng(2);
  const auto pts = NoisyArc({612345.67, 5712345.89}, 0.15, 0, 200, 40, 0.0, &rng);
  const CircleFit fit = FitCircleTaubin(pts);
  ASSERT_TRUE(fit.converged);
  EXPECT_NEAR(fit.radius_m, 0.15, 1e-6);
  EXPECT_NEAR(fit.centre_m.x(), 612345.67, 1e-6);
}

// Kåsa weights points by their distance from the centre: on a noisy 90° arc
// it pulls the circle in by centimetres; Taubin stays within a few millimetres.
TEST(AlgebraicCircleTest, KasaShrinksPartialArcsTaubinDoesNot) {
  double kasa = 0, taubin = 0;
  constexpr int kTrials = 300;
  for (int t = 0; t < kTrials; ++t) {
    std::mt19937_64 rng(static_cast<uint64_t>(t));
    const auto pts = NoisyArc({0, 0}, 0.15, 0, 90, 60, 0.01, &rng);
    kasa += FitCircleKasa(pts).radius_m - 0.15;
    taubin += FitCircleTaubin(pts).radius_m - 0.15;
  }
  EXPECT_LT(kasa / kTrials, -0.02);
  EXPECT_LT(std::abs(taubin / kTrials), 0.004);
}

TEST(AlgebraicCircleTest, DegenerateInputsDoNotConverge) {
  EXPECT_FALSE(FitCircleTaubin({{0, 0}, {1, 1}}).converged);
  EXPECT_FALSE(FitCircleKasa({{0, 0}, {1, 1}}).converged);
  EXPECT_FALSE(FitCircleTaubin({{1, 1}, {1, 1}, {1, 1}, {1, 1}}).converged);
  EXPECT_FALSE(FitCircleTaubin({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).converged);
  EXPECT_FALSE(FitCircleKasa({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).converged);
  EXPECT_EQ(FitCircleTaubin({{0, 0}, {1, 1}}).num_points, 2);
}

}  // namespace
}  // namespace forestinv::trees
