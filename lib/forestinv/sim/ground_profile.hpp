#pragma once
// The ground as a platform on a path feels it: height under the body, and the
// pitch and roll a wheeled footprint takes on it, as smooth (C2) functions of
// the distance s along the path. The raw ground is low-passed along the path
// (a tyre or a boot does not follow millimetre relief) and splined, so the
// platform's vertical acceleration and attitude rates are continuous however
// rough the height function is.
#include <functional>

#include "forestinv/sim/cubic_spline.hpp"
#include "forestinv/sim/path_planner.hpp"

namespace forestinv::sim {

struct GroundFootprint {
  double wheelbase_m = 1.0;  // front-to-rear contact distance, for pitch
  double track_m = 0.8;      // left-to-right contact distance, for roll
  double smoothing_sigma_m = 0.25;
  // Fine enough that relief shorter than the smoothing is not aliased into
  // longer waves.
  double sample_spacing_m = 0.05;
};

class GroundProfile {
 public:
  // value(0) = ground height (m), value(1) = pitch up the slope along the path
  // tangent (rad, nose up positive), value(2) = roll (rad, left side up
  // positive), each with d/ds and d²/ds².
  using Sample = UniformCubicSpline<3>::Sample;

  GroundProfile() = default;
  // Calls ground_height_m only here; nothing of it is kept.
  GroundProfile(const PlannedPath& path,
                const std::function<double(double, double)>& ground_height_m,
                const GroundFootprint& footprint);

  // s wraps for a closed path; an open one continues along its end tangents.
  Sample At(double s_m) const { return profile_.Evaluate(s_m + s_offset_m_); }

 private:
  UniformCubicSpline<3> profile_;
  double s_offset_m_ = 0;  // open paths: the spline starts before s = 0
};

}  // namespace forestinv::sim
