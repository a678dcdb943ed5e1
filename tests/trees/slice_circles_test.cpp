#include "forestinv/trees/slice_circles.hpp"

#include <gtest/gtest.h>

#include <random>
#include <utility>

namespace forestinv::trees {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& c, double r, double from_deg, double span_deg, int n,
                                 double sigma, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> a(from_deg * kPi / 180, (from_deg + span_deg) * kPi / 180);
  std::normal_distribution<double> e(0.0, sigma);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double t = a(*rng);
    out.emplace_back(c.x() + r * std::cos(t) + e(*rng), c.y() + r * std::sin(t) + e(*rng));
  }
  return out;
}

TEST(SliceCirclesTest, OneCircleIsExactOnExactPointsAndCloseOnAQuarterArc) {
  std::mt19937_64 rng(1);
  const Eigen::Vector2d c(612345.2, 6712345.7);  // UTM-sized, as maps can be
  const SliceCircle exact = FitSliceCircle(Arc(c, 0.15, 0, 360, 50, 0.0, &rng));
  ASSERT_TRUE(exact.valid);
  EXPECT_NEAR((exact.centre_m - c).norm(), 0.0, 1e-6);
  EXPECT_NEAR(exact.radius_m, 0.15, 1e-6);
  EXPECT_LT(exact.rms_m, 1e-6);
  EXPECT_EQ(exact.num_points, 50u);
  // A 90° arc with 3 mm noise: the geometric refinement keeps the radius honest.
  const SliceCircle arc = FitSliceCircle(Arc(c, 0.15, 30, 90, 300, 0.003, &rng));
  ASSERT_TRUE(arc.valid);
  EXPECT_NEAR(arc.radius_m, 0.15, 0.015);
  EXPECT_NEAR(arc.rms_m, 0.003, 0.001);
}

TEST(SliceCirclesTest, SubsetsAndDegenerateInput) {
  std::mt19937_64 rng(2);
  auto points = Arc(Eigen::Vector2d(0, 0), 0.1, 0, 360, 40, 0.0, &rng);
  const auto other = Arc(Eigen::Vector2d(3, 0), 0.2, 0, 360, 40, 0.0, &rng);
  points.insert(points.end(), other.begin(), other.end());
  std::vector<uint32_t> second;
  for (uint32_t i = 40; i < 80; ++i) second.push_back(i);
  const SliceCircle s = FitSliceCircle(points, &second);
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.radius_m, 0.2, 1e-6);
  EXPECT_FALSE(FitSliceCircle({{0, 0}, {1, 1}}).valid);
  EXPECT_FALSE(FitSliceCircle({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).valid);  // collinear
}

TEST(SliceCirclesTest, TouchingCirclesAreSeparated) {
  std::mt19937_64 rng(3);
  const std::vector<std::pair<Eigen::Vector2d, double>> truth{
      {{0, 0}, 0.10}, {{0.25, 0.02}, 0.12}, {{0.12, 0.25}, 0.09}};
  for (int k : {2, 3}) {
    std::vector<Eigen::Vector2d> points;
    for (int c = 0; c < k; ++c) {
      const auto arc = Arc(truth[c].first, truth[c].second, 0, 360, 150, 0.004, &rng);
      points.insert(points.end(), arc.begin(), arc.end());
    }
    const SliceCircle one = FitSliceCircle(points);
    const SliceCircles fit = FitSliceCircles(points, k);
    ASSERT_TRUE(fit.valid) << k;
    ASSERT_EQ(fit.circles.size(), static_cast<size_t>(k));
    EXPECT_GT(one.rms_m, 0.03) << k;
    EXPECT_LT(fit.rms_m, 0.006) << k;
    // Every true circle is found, and nearly every point of it is one circle's.
    for (int c = 0; c < k; ++c) {
      size_t found = 0;
      for (size_t f = 1; f < fit.circles.size(); ++f) {
        if ((fit.circles[f].centre_m - truth[c].first).norm() <
            (fit.circles[found].centre_m - truth[c].first).norm()) {
          found = f;
        }
      }
      EXPECT_NEAR((fit.circles[found].centre_m - truth[c].first).norm(), 0, 0.01) << k << " " << c;
      EXPECT_NEAR(fit.circles[found].radius_m, truth[c].second, 0.01) << k << " " << c;
      int same = 0;
      for (int i = 150 * c; i < 150 * (c + 1); ++i) same += static_cast<size_t>(fit.member[i]) == found;
      EXPECT_GE(same, 145) << k << " " << c;
    }
  }
}

TEST(SliceCirclesTest, TwoCirclesOnOneCircleGainLittle) {
  std::mt19937_64 rng(4);
  for (double span : {120.0, 200.0, 360.0}) {
    const auto points = Arc(Eigen::Vector2d(1, 1), 0.15, 10, span, 300, 0.004, &rng);
    const SliceCircle one = FitSliceCircle(points);
    ASSERT_TRUE(one.valid);
    EXPECT_LT(one.rms_m, 0.006) << span;
    // (Three or more circles can share one rim and pick each point's nearest;
    // stem_split rejects such overlapping circles, not the fit.)
    const SliceCircles fit = FitSliceCircles(points, 2);
    if (fit.valid) {
      EXPECT_GT(fit.rms_m, 0.5 * one.rms_m) << span;
    }
  }
}

TEST(SliceCirclesTest, OneCircleFitEqualsTheSingleFitAndBadKIsInvalid) {
  std::mt19937_64 rng(5);
  const auto points = Arc(Eigen::Vector2d(0, 0), 0.2, 0, 300, 100, 0.003, &rng);
  const SliceCircles fit = FitSliceCircles(points, 1);
  ASSERT_TRUE(fit.valid);
  EXPECT_NEAR(fit.circles[0].radius_m, FitSliceCircle(points).radius_m, 1e-12);
  EXPECT_NEAR(fit.rms_m, FitSliceCircle(points).rms_m, 1e-12);
  EXPECT_FALSE(FitSliceCircles(points, 0).valid);
  EXPECT_FALSE(FitSliceCircles(points, 9).valid);
  EXPECT_FALSE(FitSliceCircles({{0, 0}, {1, 0}, {0, 1}, {1, 1}, {2, 2}}, 2).valid);
}

}  // namespace
}  // namespace forestinv::trees
