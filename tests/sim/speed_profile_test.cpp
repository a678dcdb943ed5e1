#include "forestinv/sim/speed_profile.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

TEST(SpeedProfileTest, RestsCruisesAndStopsAfterTheDistance) {
  const SpeedProfile p(2.0, 30.0, 0.5, 4.0);
  EXPECT_DOUBLE_EQ(p.StopS(), 2.0 + 60.0 + 4.0);
  for (double t : {-1.0, 0.0, 1.0, 2.0}) {
    const PathMotion m = p.At(t);
    EXPECT_EQ(m.s_m, 0.0);
    EXPECT_EQ(m.speed_m_s, 0.0);
    EXPECT_EQ(m.accel_m_s2, 0.0);
  }
  for (double t : {6.0, 20.0, 62.0}) {
    EXPECT_NEAR(p.At(t).speed_m_s, 0.5, 1e-12) << t;
    EXPECT_NEAR(p.At(t).accel_m_s2, 0.0, 1e-12) << t;
  }
  // At cruise the platform is half a ramp behind one that started at full speed.
  EXPECT_NEAR(p.At(20.0).s_m, 0.5 * (20.0 - 2.0 - 2.0), 1e-12);
  for (double t : {66.0, 70.0, 1e4}) {
    EXPECT_EQ(p.At(t).s_m, 30.0);
    EXPECT_EQ(p.At(t).speed_m_s, 0.0);
  }
  // Cycloidal ramp: peak acceleration 2·V/T at mid-ramp.
  EXPECT_NEAR(p.At(4.0).accel_m_s2, 2 * 0.5 / 4.0, 1e-12);
}

TEST(SpeedProfileTest, SpeedAndAccelerationAreContinuousAndConsistent) {
  const SpeedProfile p(1.0, 10.0, 0.8, 3.0);
  for (double knot : {1.0, 4.0, 13.5, 16.5}) {
    const PathMotion before = p.At(knot - 1e-9), after = p.At(knot + 1e-9);
    EXPECT_NEAR(before.speed_m_s, after.speed_m_s, 1e-8) << knot;
    EXPECT_NEAR(before.accel_m_s2, after.accel_m_s2, 1e-8) << knot;
  }
  const double h = 1e-4;
  for (double t = 0.3; t < 17.0; t += 0.217) {
    const PathMotion m = p.At(t), ahead = p.At(t + h), behind = p.At(t - h);
    EXPECT_NEAR((ahead.s_m - behind.s_m) / (2 * h), m.speed_m_s, 1e-7) << t;
    EXPECT_NEAR((ahead.speed_m_s - behind.speed_m_s) / (2 * h), m.accel_m_s2, 1e-6) << t;
  }
}

TEST(SpeedProfileTest, ShortDistanceOverlapsTheRampsAndKeepsTheDistance) {
  const SpeedProfile p(0.0, 1.0, 1.0, 4.0);
  double peak = 0;
  for (double t = 0; t < 6; t += 0.01) {
    peak = std::max(peak, p.At(t).speed_m_s);
    EXPECT_GE(p.At(t).speed_m_s, 0.0);
  }
  EXPECT_LT(peak, 1.0);
  EXPECT_GT(peak, 0.1);
  EXPECT_NEAR(p.At(p.StopS() - 1e-9).s_m, 1.0, 1e-9);
}

TEST(SpeedProfileTest, RejectsBadArguments) {
  EXPECT_THROW(SpeedProfile(0, 1, 0, 1), Error);
  EXPECT_THROW(SpeedProfile(0, 1, 1, 0), Error);
  EXPECT_THROW(SpeedProfile(0, -1, 1, 1), Error);
}

}  // namespace
}  // namespace forestinv::sim
