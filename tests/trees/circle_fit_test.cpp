// The robust circle fit on synthetic slices: unbiased on the partial arcs a
// single pass sees, robust to clutter, better than its algebraic start, and
// the girth-equivalent diameter on an elliptical section.
#include "forestinv/trees/circle_fit.hpp"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/trees/algebraic_circle.hpp"
#include "trees/circle_test_points.hpp"

namespace forestinv::trees {
namespace {

using circle_testing::kPi;
using circle_testing::NoisyArc;

TEST(CircleFitTest, ExactCircleIsRecoveredWithItsQuality) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 80; ++i) {
    const double a = 2 * kPi * i / 80;
    pts.emplace_back(2.0 + 0.15 * std::cos(a), -1.0 + 0.15 * std::sin(a));
  }
  const CircleFit fit = FitCircle(pts, config::FitDbhOptions(), 7);
  ASSERT_TRUE(fit.converged);
  EXPECT_NEAR(fit.centre_m.x(), 2.0, 1e-9);
  EXPECT_NEAR(fit.centre_m.y(), -1.0, 1e-9);
  EXPECT_NEAR(fit.radius_m, 0.15, 1e-9);
  EXPECT_LT(fit.rmse_m, 1e-9);
  EXPECT_NEAR(fit.arc_coverage_deg, 360 - 360.0 / 80, 1e-9);
  EXPECT_EQ(fit.num_points, 80);
  EXPECT_EQ(fit.num_inliers, 80);
}

// The single-pass case: one side of the stem. Many seeded trials per arc and
// radius (more on short arcs, where one fit scatters by ~9 mm); the mean
// radius error must stay within 1 mm with 1 cm noise. The noise here is
// isotropic, so is the bias correction's noise model (the default, "range",
// is LiDAR's; see UnbiasedUnderRangeNoise). Trials run in parallel, each with
// its own generator, so the figures do not depend on the threads.
TEST(CircleFitTest, UnbiasedOnPartialArcs) {
  config::FitDbhOptions options;
  options.noise_model = "isotropic";
  for (double span : {360.0, 180.0, 120.0}) {
    const int trials = span > 300 ? 400 : span > 150 ? 800 : 2000;
    for (double r : {0.10, 0.20, 0.30}) {
      std::vector<double> error(static_cast<size_t>(trials), std::nan(""));
      tbb::parallel_for(0, trials, [&](int t) {
        std::mt19937_64 rng(static_cast<uint64_t>(t) * 7919 + static_cast<uint64_t>(span * 10 + r * 1000));
        const double start = std::uniform_real_distribution<double>(0, 360)(rng);
        const auto pts = NoisyArc({0.3, 0.4}, r, start, span, 60, 0.01, &rng);
        const CircleFit fit = FitCircle(pts, options, static_cast<uint64_t>(t));
        if (fit.converged) error[static_cast<size_t>(t)] = fit.radius_m - r;
      });
      double sum = 0, sum_sq = 0;
      int converged = 0;
      for (double e : error) {
        if (std::isnan(e)) continue;
        ++converged;
        sum += e;
        sum_sq += e * e;
      }
      const double mean = sum / converged;
      const double sd = std::sqrt(sum_sq / converged - mean * mean);
      std::printf(
          "arc %3.0f deg r %.2f m: mean radius error %+.2f mm (standard error %.2f), sd %.2f mm (%d/%d)\n",
          span, r, mean * 1e3, sd / std::sqrt(converged) * 1e3, sd * 1e3, converged, trials);
      EXPECT_EQ(converged, trials) << span << " deg, r " << r;
      EXPECT_LE(std::abs(mean), 0.001) << span << " deg, r " << r;
    }
  }
}

// Without the second-order bias correction the least-squares circle is
// measurably too large on a thin stem: the correction is doing real work.
TEST(CircleFitTest, BiasCorrectionRemovesTheOutwardBias) {
  config::FitDbhOptions corrected, plain;
  plain.correct_radius_bias = false;
  double sum_corrected = 0, sum_plain = 0;
  constexpr int kTrials = 400;
  for (int t = 0; t < kTrials; ++t) {
    std::mt19937_64 rng(static_cast<uint64_t>(t));
    const auto pts = NoisyArc({0, 0}, 0.08, 0, 360, 60, 0.01, &rng);
    sum_corrected += FitCircle(pts, corrected, 1).radius_m - 0.08;
    sum_plain += FitCircle(pts, plain, 1).radius_m - 0.08;
  }
  // σ²/(2r) = 0.63 mm; the trials' standard error is ~0.07 mm.
  EXPECT_GT(sum_plain / kTrials, 0.0004);
  EXPECT_LT(std::abs(sum_corrected / kTrials), 0.0002);
}

// A slice as one pass of a LiDAR sees it: a far sensor, returns evenly
// spread across the stem's silhouette (the visible 180°), 1 cm of range noise
// along the line of sight. Uncorrected, the least-squares circle is too small
// by ~σ²/r (the noise at the silhouette runs along the circle and across
// it at once); the "range" noise model removes that to within 1 mm, the
// isotropic model does not.
TEST(CircleFitTest, UnbiasedUnderRangeNoise) {
  config::FitDbhOptions range, isotropic, none;
  isotropic.noise_model = "isotropic";
  none.correct_radius_bias = false;
  for (double r : {0.10, 0.20, 0.30}) {
    constexpr int kTrials = 800;
    std::vector<Eigen::Vector3d> error(kTrials);
    tbb::parallel_for(0, kTrials, [&](int t) {
      std::mt19937_64 rng(static_cast<uint64_t>(t) + static_cast<uint64_t>(r * 1e4));
      std::uniform_real_distribution<double> lateral(-r, r);
      std::normal_distribution<double> noise(0, 0.01);
      std::vector<Eigen::Vector2d> pts;
      for (int i = 0; i < 100; ++i) {
        const double x = lateral(rng);
        pts.emplace_back(x, -std::sqrt(r * r - x * x) + noise(rng));  // the sensor is far down −y
      }
      error[static_cast<size_t>(t)] =
          Eigen::Vector3d(FitCircle(pts, range, 1).radius_m - r, FitCircle(pts, isotropic, 1).radius_m - r,
                          FitCircle(pts, none, 1).radius_m - r);
    });
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& e : error) mean += e / kTrials;
    std::printf(
        "range noise, 180 deg, r %.2f m: mean radius error %+.2f mm (range model), %+.2f (isotropic), "
        "%+.2f (none)\n",
        r, mean.x() * 1e3, mean.y() * 1e3, mean.z() * 1e3);
    EXPECT_LE(std::abs(mean.x()), 0.001) << r;
    if (r < 0.15) {
      EXPECT_LT(mean.y(), -0.0015) << r;
      EXPECT_LT(mean.z(), -0.0015) << r;
    }
  }
}

// 20 % of the slice is clutter: a branch crossing it and scattered understory
// returns. RANSAC keeps the stem; a plain least-squares fit does not.
TEST(CircleFitTest, RansacRejectsTwentyPercentClutter) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int good = 0;
  for (int trial = 0; trial < 50; ++trial) {
    auto pts = NoisyArc({0, 0}, 0.2, 30.0 * trial, 200, 80, 0.008, &rng);
    for (int i = 0; i < 10; ++i)
      pts.emplace_back(0.25 + 0.03 * i, 0.1 + 0.01 * i + 0.003 * u(rng));  // branch
    for (int i = 0; i < 10; ++i) pts.emplace_back(u(rng), u(rng));         // scatter
    const CircleFit fit = FitCircle(pts, config::FitDbhOptions(), static_cast<uint64_t>(trial));
    const CircleFit plain = FitCircleTaubin(pts);
    ASSERT_TRUE(fit.converged) << trial;
    EXPECT_NEAR(fit.radius_m, 0.2, 0.006) << trial;
    EXPECT_LT(fit.centre_m.norm(), 0.008) << trial;
    EXPECT_GE(fit.num_inliers, 74) << trial;  // ~99 % of the 80 stem points, few clutter points
    EXPECT_LE(fit.num_inliers, 84) << trial;
    good += std::abs(plain.radius_m - 0.2) > 0.02 ? 1 : 0;
  }
  // The clutter really is harmful: without RANSAC most fits are off by > 2 cm.
  EXPECT_GT(good, 40);
}

// On noisy 120° arcs Ceres converges every time, its circle is never farther
// from the points (RMS distance) than the Taubin circle it starts from, and
// the final fit's radius bias is smaller than Taubin's. Kåsa, for scale, is
// off by centimetres.
TEST(CircleFitTest, GeometricRefinementBeatsAlgebraicStart) {
  config::FitDbhOptions options;
  options.robust_loss = "none";  // the pure least-squares comparison
  options.noise_model = "isotropic";
  double alg_abs = 0, geo_abs = 0, alg_bias = 0, geo_bias = 0, kasa_bias = 0;
  constexpr int kTrials = 2000;
  for (int t = 0; t < kTrials; ++t) {
    std::mt19937_64 rng(static_cast<uint64_t>(t) + 100);
    const auto pts = NoisyArc({0, 0}, 0.12, 0, 120, 50, 0.01, &rng);
    const CircleFit start = FitCircleTaubin(pts);
    ASSERT_TRUE(start.converged);
    const CircleFit geo = RefineCircleGeometric(pts, start, options);
    ASSERT_TRUE(geo.converged) << t;
    EXPECT_LE(geo.rmse_m, start.rmse_m + 1e-12);
    const CircleFit full = FitCircle(pts, options, static_cast<uint64_t>(t));
    ASSERT_TRUE(full.converged) << t;
    alg_abs += std::abs(start.radius_m - 0.12);
    geo_abs += std::abs(full.radius_m - 0.12);
    alg_bias += start.radius_m - 0.12;
    geo_bias += full.radius_m - 0.12;
    kasa_bias += FitCircleKasa(pts).radius_m - 0.12;
  }
  std::printf(
      "120 deg arc r 0.12 m, noise 1 cm: mean |error| Taubin %.2f mm, fit %.2f mm; "
      "bias Kasa %+.2f, Taubin %+.2f, fit %+.2f mm\n",
      alg_abs / kTrials * 1e3, geo_abs / kTrials * 1e3, kasa_bias / kTrials * 1e3, alg_bias / kTrials * 1e3,
      geo_bias / kTrials * 1e3);
  EXPECT_LT(std::abs(geo_bias), 0.6 * std::abs(alg_bias));
  EXPECT_LT(kasa_bias / kTrials, -0.005);
}

// An elliptical section: the least-squares circle's mean radius is the
// ellipse's mean distance from its centre, which for points spread evenly in
// the ellipse's parameter is exactly perimeter / 2π — so 2r is the
// girth-equivalent diameter a tape reads (the truth's definition), not the
// area-equivalent 2√(ab).
TEST(CircleFitTest, EllipseGivesGirthEquivalentDiameter) {
  const double a = 0.18, b = 0.12;
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  const double girth = kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));  // Ramanujan
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.003);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 400; ++i) {
    const double t = 2 * kPi * (i + 0.5) / 400;
    const double rot = 0.6;  // the major axis points anywhere
    const Eigen::Vector2d e(a * std::cos(t), b * std::sin(t));
    pts.emplace_back(1 + std::cos(rot) * e.x() - std::sin(rot) * e.y() + noise(rng),
                     2 + std::sin(rot) * e.x() + std::cos(rot) * e.y() + noise(rng));
  }
  config::FitDbhOptions options;
  options.ransac_threshold_m = 0.05;  // ±3 cm of ellipse around the circle are stem, not clutter
  const CircleFit fit = FitCircle(pts, options, 1);
  ASSERT_TRUE(fit.converged);
  std::printf("ellipse %.0f x %.0f cm: 2r %.2f cm, girth/pi %.2f cm, area-equivalent %.2f cm\n", 200 * a,
              200 * b, 200 * fit.radius_m, 100 * girth / kPi, 200 * std::sqrt(a * b));
  EXPECT_NEAR(2 * fit.radius_m, girth / kPi, 0.002);
  EXPECT_GT(std::abs(2 * fit.radius_m - 2 * std::sqrt(a * b)), 0.006);
  EXPECT_EQ(fit.num_inliers, 400);
}

// The axis slices' cheap fit: RANSAC and Taubin, no Ceres. Its centre
// survives the same clutter, to within a few millimetres.
TEST(CircleFitTest, AlgebraicRobustFitFindsTheCentre) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  auto pts = NoisyArc({1, 2}, 0.15, 0, 180, 100, 0.01, &rng);
  for (int i = 0; i < 25; ++i) pts.emplace_back(1 + u(rng), 2 + u(rng));
  const CircleFit fit = FitCircleAlgebraicRobust(pts, config::FitDbhOptions(), 1);
  ASSERT_TRUE(fit.converged);
  EXPECT_LT((fit.centre_m - Eigen::Vector2d(1, 2)).norm(), 0.006);
  EXPECT_NEAR(fit.radius_m, 0.15, 0.006);
  EXPECT_EQ(fit.num_points, 125);
  EXPECT_GE(fit.num_inliers, 95);
  EXPECT_FALSE(FitCircleAlgebraicRobust({{0, 0}, {1, 0}, {0, 1}}, config::FitDbhOptions(), 1).converged);
}

TEST(CircleFitTest, TooFewPointsDoNotConverge) {
  std::mt19937_64 rng(2);
  const auto pts = NoisyArc({0, 0}, 0.2, 0, 360, 8, 0.005, &rng);
  const CircleFit fit = FitCircle(pts, config::FitDbhOptions(), 1);  // min_points 12
  EXPECT_FALSE(fit.converged);
  EXPECT_EQ(fit.num_points, 8);
}

TEST(CircleFitTest, CollinearPointsDoNotConverge) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(0.01 * i, 0.5);
  EXPECT_FALSE(FitCircle(pts, config::FitDbhOptions(), 1).converged);
  EXPECT_FALSE(FitCircleTaubin(pts).converged);
}

TEST(CircleFitTest, SameSeedSameResultAndSeedsAgree) {
  std::mt19937_64 rng(9);
  auto pts = NoisyArc({0, 0}, 0.2, 0, 150, 60, 0.01, &rng);
  for (int i = 0; i < 15; ++i) pts.emplace_back(0.3 + 0.01 * i, 0.05 * i);
  const config::FitDbhOptions options;
  const CircleFit a = FitCircle(pts, options, 42), b = FitCircle(pts, options, 42);
  EXPECT_EQ(a.radius_m, b.radius_m);
  EXPECT_EQ(a.centre_m, b.centre_m);
  EXPECT_EQ(a.num_inliers, b.num_inliers);
  const CircleFit c = FitCircle(pts, options, 43);
  EXPECT_NEAR(a.radius_m, c.radius_m, 1e-6);  // RANSAC only picks the inliers; refinement decides
}

TEST(CircleFitTest, ArcCoverageFromLargestGap) {
  std::vector<Eigen::Vector2d> pts{{1, 0}, {0, 1}, {-1, 0}};
  EXPECT_NEAR(ArcCoverageDeg(pts, {0, 0}), 180, 1e-9);
  pts.emplace_back(0, -1);
  EXPECT_NEAR(ArcCoverageDeg(pts, {0, 0}), 270, 1e-9);
  // The gap may straddle ±180°.
  EXPECT_NEAR(ArcCoverageDeg({{-1, 0.1}, {-1, -0.1}}, {0, 0}), 2 * std::atan(0.1) * 180 / kPi, 1e-9);
  EXPECT_EQ(ArcCoverageDeg({{1, 0}}, {0, 0}), 0);
}

TEST(CircleFitTest, UnknownLossNamesTheKey) {
  config::FitDbhOptions options;
  options.robust_loss = "tukey";
  std::mt19937_64 rng(1);
  const auto pts = NoisyArc({0, 0}, 0.2, 0, 360, 30, 0.0, &rng);
  try {
    RefineCircleGeometric(pts, FitCircleTaubin(pts), options);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fit_dbh.robust_loss"), std::string::npos) << e.what();
  }
}

TEST(CircleFitTest, CauchyLossAlsoFits) {
  config::FitDbhOptions options;
  options.robust_loss = "cauchy";
  std::mt19937_64 rng(4);
  const auto pts = NoisyArc({0, 0}, 0.25, 0, 200, 100, 0.01, &rng);
  const CircleFit fit = FitCircle(pts, options, 3);
  ASSERT_TRUE(fit.converged);
  EXPECT_NEAR(fit.radius_m, 0.25, 0.006);
}

}  // namespace
}  // namespace forestinv::trees
