#include "forestinv/sim/ground_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

TEST(GroundProfileTest, OnAPlaneTheFootprintTakesTheSlope) {
  const double gx = std::tan(20 * kDeg), gy = 0.1;
  auto plane = [&](double x, double y) { return gx * x + gy * y + 3.0; };
  const PlannedPath path = PlanPath("transect", 25, 25, 2);
  const GroundProfile ground(path, plane, GroundFootprint{});
  // Exact on the straight runs; where the path bends, the along-path low-pass
  // (σ = 0.25 m) shifts a quantity f by ≈ σ²/2·d²f/ds² (height: tan20°·κ with
  // κ ≤ 0.05 /m; roll: tan20°·dκ/ds at the ends of the bends), < 1 mm and
  // ~0.02°; the bounds below are twice that.
  for (double s = 0; s <= path.LengthM(); s += 0.37) {
    const auto p = path.xy_of_s.Evaluate(s);
    const Eigen::Vector2d along = p.d1.normalized(), left(-along.y(), along.x());
    const GroundProfile::Sample g = ground.At(s);
    EXPECT_NEAR(g.value(0), plane(p.value.x(), p.value.y()), 2e-3) << s;
    const double pitch = std::atan(gx * along.x() + gy * along.y());
    EXPECT_NEAR(g.value(1), pitch, 0.05 * kDeg) << s;
    EXPECT_NEAR(g.value(2), std::atan((gx * left.x() + gy * left.y()) * std::cos(pitch)),
                0.05 * kDeg);
  }
}

TEST(GroundProfileTest, SmoothsMicroRelief) {
  // 2 cm ripples 0.2 m long across the transect: far shorter than a tyre follows.
  auto rippled = [](double x, double /*y*/) { return 0.02 * std::sin(31.4 * x); };
  const PlannedPath path = PlanPath("transect", 25, 25, 2);
  const GroundProfile ground(path, rippled, GroundFootprint{});
  double peak_height = 0, peak_pitch = 0;
  for (double s = 0; s < path.LengthM(); s += 0.013) {
    peak_height = std::max(peak_height, std::abs(ground.At(s).value(0)));
    peak_pitch = std::max(peak_pitch, std::abs(ground.At(s).value(1)));
  }
  EXPECT_LT(peak_height, 0.002);
  EXPECT_LT(peak_pitch, 0.1 * kDeg);
}

TEST(GroundProfileTest, WrapsOnALoop) {
  auto hills = [](double x, double y) { return 0.5 * std::sin(0.3 * x) + 0.2 * std::cos(0.4 * y); };
  const PlannedPath loop = PlanPath("loop", 25, 25, 2);
  const GroundProfile ground(loop, hills, GroundFootprint{});
  for (double s : {0.0, 3.3, 40.0}) {
    const auto p = loop.xy_of_s.Evaluate(s).value;
    EXPECT_NEAR(ground.At(s).value(0), hills(p.x(), p.y()), 0.01);
    EXPECT_NEAR((ground.At(s).value - ground.At(s + loop.LengthM()).value).norm(), 0, 1e-12);
  }
}

}  // namespace
}  // namespace forestinv::sim
