// The shared-ellipse section fit: its girth, and how it finds an ellipse
// where the data show one and keeps to circles where they do not.
#include "forestinv/trees/stem_section_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "trees/circle_test_points.hpp"

namespace forestinv::trees {
namespace {

using circle_testing::kPi;

TEST(StemSectionFitTest, GirthOfTheSection) {
  EXPECT_NEAR(SectionGirthM(0.2, {0, 0}), 2 * kPi * 0.2, 1e-12);
  const double g = SectionGirthM(0.2, {0.01, 0});
  EXPECT_GT(g, 2 * kPi * 0.2);                                // out of round adds girth…
  EXPECT_LT(g, 2 * kPi * 0.2 * 1.01);                         // …at second order
  EXPECT_NEAR(SectionGirthM(0.2, {0.006, 0.008}), g, 1e-12);  // whatever the orientation
  EXPECT_NEAR(SectionEllipticity(0.2, {0.006, 0.008}), 0.02 / 0.21, 1e-12);
  EXPECT_EQ(SectionEllipticity(0.2, {0, 0}), 0);
}

// Slices of an ellipse (semi-axes a, b): the harmonic is about (a − b)/2 along
// the major axis, the mean radius (a + b)/2, and the perimeter the ellipse's.
std::vector<SectionSlice> EllipseSlices(double a, double b, double major_rad, double start_deg,
                                        double span_deg, double sigma, int n, std::mt19937_64* rng) {
  std::vector<SectionSlice> slices;
  std::uniform_real_distribution<double> t_dist(start_deg * kPi / 180, (start_deg + span_deg) * kPi / 180);
  std::normal_distribution<double> noise(0, sigma);
  for (int k = 0; k < 3; ++k) {
    SectionSlice s;
    const Eigen::Vector2d centre(0.01 * k, -0.005 * k);
    for (int i = 0; i < n; ++i) {
      const double t = t_dist(*rng);
      const Eigen::Vector2d e(a * std::cos(t), b * std::sin(t));
      // One draw per statement, y's first (as g++ evaluated the arguments):
      // the same points from every compiler.
      const double ny = noise(*rng), nx = noise(*rng);
      s.inliers_m.push_back(centre + Eigen::Vector2d(std::cos(major_rad) * e.x() - std::sin(major_rad) * e.y() + nx,
                                                     std::sin(major_rad) * e.x() + std::cos(major_rad) * e.y() + ny));
    }
    s.circle.converged = true;
    s.circle.centre_m = centre;
    s.circle.radius_m = 0.5 * (a + b);
    s.circle.rmse_m = sigma;
    slices.push_back(s);
  }
  return slices;
}

TEST(StemSectionFitTest, FindsTheEllipseAllRound) {
  std::mt19937_64 rng(1);
  const double a = 0.16, b = 0.14, major = 0.7;
  config::FitDbhOptions options;
  options.noise_model = "isotropic";
  const SectionFit fit = FitStemSection(EllipseSlices(a, b, major, 0, 360, 0.003, 300, &rng), options);
  ASSERT_TRUE(fit.converged);
  ASSERT_EQ(fit.radii_m.size(), 3u);
  // ρ ≈ r + ((a − b)/2)·cos 2(θ − major): (a, b) harmonic = amplitude·(cos 2major, sin 2major).
  EXPECT_NEAR(fit.harmonic_m.norm(), (a - b) / 2, 0.001);
  EXPECT_NEAR(std::atan2(fit.harmonic_m.y(), fit.harmonic_m.x()) / 2, major, 0.05);
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  const double ellipse_girth = kPi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(SectionGirthM(fit.radii_m[k], fit.harmonic_m) / kPi, ellipse_girth / kPi, 0.001) << k;
    EXPECT_NEAR((fit.centres_m[k] - Eigen::Vector2d(0.01 * k, -0.005 * k)).norm(), 0, 0.001) << k;
  }
  EXPECT_NEAR(fit.rmse_m, 0.003, 0.0005);
}

// One side of the same ellipse, seen across its flat side: circles would
// take that side's large curvature radius; the section fit does not.
TEST(StemSectionFitTest, HalfAnEllipseSeenFromItsFlatSide) {
  std::mt19937_64 rng(2);
  const double a = 0.16, b = 0.14;
  config::FitDbhOptions options;
  options.noise_model = "isotropic";
  const auto slices =
      EllipseSlices(a, b, 0, 0, 180, 0.003, 300, &rng);  // t ∈ [0°, 180°]: centred on the minor axis
  const SectionFit fit = FitStemSection(slices, options);
  ASSERT_TRUE(fit.converged);
  const double tape = SectionGirthM(fit.radii_m[1], fit.harmonic_m) / kPi;
  EXPECT_NEAR(tape, a + b, 0.003);
}

// A circle seen over 90°: the harmonic is not observable, and the prior keeps it small.
TEST(StemSectionFitTest, PriorKeepsShortArcsRound) {
  std::mt19937_64 rng(3);
  config::FitDbhOptions options;
  options.noise_model = "isotropic";
  const SectionFit fit = FitStemSection(EllipseSlices(0.15, 0.15, 0, 45, 90, 0.01, 100, &rng), options);
  ASSERT_TRUE(fit.converged);
  EXPECT_LT(fit.harmonic_m.norm(), 0.03 * 0.15);
  EXPECT_FALSE(FitStemSection({}, options).converged);
}

}  // namespace
}  // namespace forestinv::trees
