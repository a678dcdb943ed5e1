#include "forestinv/sim/stem_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

StemShape Shape() {
  StemShape s;
  s.r_bh_m = 0.12;
  s.length_m = 16;
  s.taper_exponent = 0.7;
  s.buttress_flare = 0.3;
  s.bark_seed = 5;
  return s;
}

TEST(StemSurfaceTest, NominalRadiusProfile) {
  const StemSurface surface(Shape());
  EXPECT_NEAR(surface.NominalRadiusAt(1.3), 0.12, 1e-12);
  EXPECT_GT(surface.NominalRadiusAt(0.0), 0.12 * 1.25);  // flared base
  EXPECT_EQ(surface.NominalRadiusAt(-0.5), surface.NominalRadiusAt(0.0));
  EXPECT_EQ(surface.NominalRadiusAt(16.0), 0.0);
  double prev = surface.NominalRadiusAt(0.0);
  for (double s = 0.1; s < 16; s += 0.1) {  // tapers monotonically
    const double r = surface.NominalRadiusAt(s);
    EXPECT_LT(r, prev) << s;
    prev = r;
  }
}

TEST(StemSurfaceTest, EllipseHasTheConfiguredAxisRatioAndEqualArea) {
  StemShape shape = Shape();
  shape.ellipticity = 0.1;
  const StemSurface surface(shape);
  const double major = surface.RadiusAt(1.3, 0.0), minor = surface.RadiusAt(1.3, kPi / 2);
  EXPECT_NEAR(1 - minor / major, 0.1, 1e-12);
  EXPECT_NEAR(major * minor, 0.12 * 0.12, 1e-12);
  EXPECT_NEAR(surface.RadiusAt(1.3, kPi), major, 1e-12);
}

TEST(StemSurfaceTest, BarkReliefIsBoundedZeroMeanAndVerticallyCorrelated) {
  StemShape shape = Shape();
  shape.bark_roughness_m = 0.003;
  const StemSurface surface(shape);
  double peak = 0, mean = 0, step_diff = 0;
  const int n = 720;
  for (int k = 0; k < n; ++k) {
    const double th = 2 * kPi * k / n;
    const double r = surface.BarkRelief(1.3, th);
    peak = std::max(peak, std::abs(r));
    mean += r / n;
    step_diff = std::max(step_diff, std::abs(surface.BarkRelief(1.35, th) - r));
  }
  EXPECT_LE(peak, 0.003 + 1e-12);
  EXPECT_GT(peak, 0.001);
  EXPECT_NEAR(mean, 0.0, 1e-6);
  EXPECT_LT(step_diff, 0.001);  // 5 cm up the stem the ridges are nearly the same
}

}  // namespace
}  // namespace forestinv::sim
