#include "forestinv/sim/path_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

double Curvature(const UniformCubicSpline<2>::Sample& s) {
  return (s.d1.x() * s.d2.y() - s.d1.y() * s.d2.x()) / std::pow(s.d1.norm(), 3);
}

std::string ErrorOf(const std::string& path, double x, double y, double inset) {
  try {
    PlanPath(path, x, y, inset);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Every kind: arc-length parameterised (unit tangent), curvature bounded and
// continuous (what keeps the platform's acceleration continuous).
TEST(PathPlannerTest, EveryPathIsArcLengthParameterisedWithSmoothCurvature) {
  for (const char* kind : {"loop", "lawnmower", "transect"}) {
    const PlannedPath path = PlanPath(kind, 25, 25, 2);
    double worst_speed_error = 0, worst_curvature = 0, worst_curvature_step = 0;
    double previous = Curvature(path.xy_of_s.Evaluate(0));
    for (double s = 0; s <= path.LengthM(); s += 0.01) {
      const auto sample = path.xy_of_s.Evaluate(s);
      worst_speed_error = std::max(worst_speed_error, std::abs(sample.d1.norm() - 1.0));
      const double k = Curvature(sample);
      worst_curvature = std::max(worst_curvature, std::abs(k));
      worst_curvature_step = std::max(worst_curvature_step, std::abs(k - previous));
      previous = k;
    }
    EXPECT_LT(worst_speed_error, 1e-4) << kind;
    // Turns are 3 m fillets (20 m for the transect). Smoothing the points of
    // an arc of radius r with a Gaussian of σ = 1 m along it gives an arc of
    // radius r·exp(−σ²/2r²), 2.84 m for r = 3 m.
    EXPECT_LT(worst_curvature, 1 / (3.0 * std::exp(-1.0 / 18.0)) + 1e-3) << kind;
    // Over 1 cm the curvature changes by a tiny fraction of its range.
    EXPECT_LT(worst_curvature_step, 2e-3) << kind;
  }
}

TEST(PathPlannerTest, LoopIsClosedInsideThePlotAndCrossesTheCentre) {
  const PlannedPath path = PlanPath("loop", 25, 25, 2);
  EXPECT_TRUE(path.closed);
  const auto polyline = PathPolyline(path, 0.5);
  EXPECT_EQ(polyline.front(), polyline.back());
  EXPECT_NEAR((polyline[1] - polyline[0]).norm(), 0.5, 0.01);
  double max_x = 0, max_y = 0;
  // Entries into a 0.2 m disc round the centre over one period (the pass at
  // s = 0 is entered just before s = L).
  int centre_passes = 0;
  bool near_centre = path.xy_of_s.Evaluate(path.LengthM() - 0.05).value.norm() < 0.2;
  for (double s = 0; s < path.LengthM(); s += 0.05) {
    const Eigen::Vector2d p = path.xy_of_s.Evaluate(s).value;
    max_x = std::max(max_x, std::abs(p.x()));
    max_y = std::max(max_y, std::abs(p.y()));
    const bool near = p.norm() < 0.2;
    if (near && !near_centre) ++centre_passes;
    near_centre = near;
  }
  EXPECT_LE(max_x, 12.5 - 2 + 1e-6);
  EXPECT_LE(max_y, 12.5 - 2 + 1e-6);
  // It reaches out towards the inset edge on every side.
  EXPECT_GT(max_x, 10.0);
  EXPECT_GT(max_y, 9.5);
  EXPECT_EQ(centre_passes, 2);
  // s = 0 is the centre crossing.
  EXPECT_LT(path.xy_of_s.Evaluate(0).value.norm(), 1e-6);
  EXPECT_GT(path.LengthM(), 80);
  EXPECT_LT(path.LengthM(), 110);
}

TEST(PathPlannerTest, LawnmowerLanesRunAlongTheLongerAxis5To8MetresApart) {
  for (bool wide : {true, false}) {
    const double sx = wide ? 40 : 20, sy = wide ? 20 : 40;
    const PlannedPath path = PlanPath("lawnmower", sx, sy, 2);
    EXPECT_FALSE(path.closed);
    // Where the path crosses the plot's short midline, it is on a lane.
    std::vector<double> lanes;
    double previous = 0;
    for (double s = 0; s <= path.LengthM(); s += 0.02) {
      const Eigen::Vector2d p = path.xy_of_s.Evaluate(s).value;
      const double along = wide ? p.x() : p.y(), across = wide ? p.y() : p.x();
      if (s > 0 && (along > 0) != (previous > 0)) lanes.push_back(across);
      previous = along;
    }
    ASSERT_GE(lanes.size(), 3u) << wide;
    std::sort(lanes.begin(), lanes.end());
    for (size_t k = 1; k < lanes.size(); ++k) {
      EXPECT_GE(lanes[k] - lanes[k - 1], 5.0);
      EXPECT_LE(lanes[k] - lanes[k - 1], 8.0);
    }
    EXPECT_NEAR(lanes.front(), -(0.5 * std::min(sx, sy) - 2), 1e-6);
    EXPECT_NEAR(lanes.back(), 0.5 * std::min(sx, sy) - 2, 1e-6);
  }
}

TEST(PathPlannerTest, TransectIsOpenAndRunsBeyondThePlot) {
  const PlannedPath path = PlanPath("transect", 25, 25, 2);
  EXPECT_FALSE(path.closed);
  const Eigen::Vector2d start = path.xy_of_s.Evaluate(0).value;
  const Eigen::Vector2d end = path.xy_of_s.Evaluate(path.LengthM()).value;
  EXPECT_LT(start.x(), -12.5 - 4);
  EXPECT_GT(end.x(), 12.5 + 4);
  EXPECT_GT((end - start).norm(), 30);
  const auto polyline = PathPolyline(path, 0.5);
  EXPECT_NEAR((polyline.back() - end).norm(), 0, 1e-9);
  for (const auto& p : polyline) EXPECT_LT(std::abs(p.y()), 0.15 * 10.5);
}

TEST(PathPlannerTest, RejectsUnknownPathsAndInsetsThatLeaveNoRoom) {
  EXPECT_NE(ErrorOf("spiral", 25, 25, 2).find("platform.path:"), std::string::npos);
  EXPECT_NE(ErrorOf("loop", 25, 25, 12).find("platform.path_inset_m"), std::string::npos);
  EXPECT_NE(ErrorOf("lawnmower", 25, 4, 1).find("platform.path_inset_m"), std::string::npos);
  EXPECT_EQ(ErrorOf("loop", 8, 8, 1), "");
}

}  // namespace
}  // namespace forestinv::sim
