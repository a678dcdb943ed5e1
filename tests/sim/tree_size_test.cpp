#include "forestinv/sim/tree_size.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

// Mean of Weibull(k, λ) truncated to [lo, hi], by midpoint integration of the pdf.
double TruncatedWeibullMean(double k, double lambda, double lo, double hi) {
  double num = 0, den = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double d = lo + (hi - lo) * (i + 0.5) / n;
    const double pdf = k / lambda * std::pow(d / lambda, k - 1) * std::exp(-std::pow(d / lambda, k));
    num += d * pdf;
    den += pdf;
  }
  return num / den;
}

TEST(TreeSizeTest, DbhIsTruncatedWeibull) {
  config::SceneOptions o;  // shape 3, scale 25, [14, 33]
  SceneRng rng(1, SceneStream::kTree, 0);
  const int n = 20000;
  double sum = 0, sum_sq = 0;
  int below_20 = 0;
  for (int i = 0; i < n; ++i) {
    const double d = DrawDbhCm(o, &rng);
    ASSERT_GE(d, o.dbh_min_cm);
    ASSERT_LE(d, o.dbh_max_cm);
    sum += d;
    sum_sq += d * d;
    below_20 += d < 20;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, TruncatedWeibullMean(3, 25, 14, 33), 3 * sd / std::sqrt(n));
  // P(d < 20 | 14 ≤ d ≤ 33) from the CDF F = 1 − exp(−(d/25)³).
  const auto f = [](double d) { return 1 - std::exp(-std::pow(d / 25, 3)); };
  const double p20 = (f(20) - f(14)) / (f(33) - f(14));
  EXPECT_NEAR(static_cast<double>(below_20) / n, p20, 0.015);
}

TEST(TreeSizeTest, DbhFromAFarTailFallsBackInsideTheRange) {
  config::SceneOptions o;
  o.dbh_weibull_scale_cm = 2;
  o.dbh_min_cm = 60;
  o.dbh_max_cm = 70;
  SceneRng rng(2, SceneStream::kTree, 0);
  for (int i = 0; i < 100; ++i) {
    const double d = DrawDbhCm(o, &rng);
    EXPECT_GE(d, 60);
    EXPECT_LE(d, 70);
  }
}

TEST(TreeSizeTest, NaslundCurveAndItsScatter) {
  config::SceneOptions o;  // a = 1.6, b = 0.21
  // d = 25: 1.3 + 625 / (1.6 + 5.25)² = 1.3 + 625 / 46.9225.
  EXPECT_NEAR(NaslundHeightM(o, 25), 1.3 + 625 / 46.9225, 1e-12);
  SceneRng rng(3, SceneStream::kTree, 0);
  double lo = 1e9, hi = 0;
  for (int i = 0; i < 2000; ++i) {
    const double h = DrawHeightM(o, 25, &rng) / NaslundHeightM(o, 25);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_GE(lo, 0.95);
  EXPECT_LE(hi, 1.05);
  EXPECT_LT(lo, 0.96);
  EXPECT_GT(hi, 1.04);
}

TEST(TreeSizeTest, StemReachGrowsWithLeanAndHeight) {
  config::SceneOptions o;
  o.lean_max_deg = 0;
  o.sweep_max_m = 0;
  const double upright = MaxStemReachM(o, 2.0);
  EXPECT_GT(upright, o.dbh_max_cm / 200 * (1 + o.buttress_flare));
  o.lean_max_deg = 10;
  EXPECT_NEAR(MaxStemReachM(o, 2.0) - upright, 2.0 * std::tan(10 * 3.14159265358979 / 180), 1e-9);
}

}  // namespace
}  // namespace forestinv::sim
