#include "forestinv/sim/stem_axis.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(StemAxisTest, StraightLeaningAxisIsParametrisedByArcLength) {
  const Eigen::Vector3d dir = Eigen::Vector3d(0.2, 0.1, 1).normalized();
  const StemAxis axis(Eigen::Vector3d(1, 2, 3), dir, 15, 0.0, Eigen::Vector3d::UnitX());
  for (double s : {-0.4, 0.0, 1.3, 7.7, 15.0, 16.0}) {
    EXPECT_NEAR(axis.ParamAtArcLength(s), s, 1e-12);
    EXPECT_NEAR((axis.PointAt(s) - (Eigen::Vector3d(1, 2, 3) + s * dir)).norm(), 0, 1e-12);
  }
  EXPECT_NEAR(axis.PointAt(axis.ParamAtHeight(4.0)).z(), 7.0, 1e-9);
}

TEST(StemAxisTest, SweepBowsTheAxisAndLengthensIt) {
  const double length = 20, sweep = 0.3;
  const StemAxis axis(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), length, sweep,
                      Eigen::Vector3d::UnitY());
  EXPECT_NEAR(axis.PointAt(10).y(), sweep, 1e-12);  // largest at mid-length
  EXPECT_NEAR(axis.PointAt(0).y(), 0, 1e-12);
  EXPECT_NEAR(axis.PointAt(20).y(), 0, 1e-12);
  EXPECT_NEAR(axis.TangentAt(0).y(), 0, 1e-12);  // leaves the ground along the lean
  // Arc length of z ↦ (0, 0.15(1 − cos(2πz/20)), z), by fine midpoint integration.
  double exact = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = length * (i + 0.5) / n;
    exact += std::hypot(1.0, sweep * kPi / length * std::sin(2 * kPi * z / length)) * length / n;
  }
  EXPECT_GT(axis.ArcLength(), length);
  EXPECT_NEAR(axis.ArcLength(), exact, 1e-7);
  for (double s : {0.5, 1.3, 9.0, 19.9}) {
    EXPECT_NEAR(axis.ArcLengthAt(axis.ParamAtArcLength(s)), s, 1e-12);
  }
}

}  // namespace
}  // namespace forestinv::sim
