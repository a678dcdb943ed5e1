#pragma once
// The platform's nominal 2-D path through a plot centred on the origin, as an
// arc-length parameterised C2 curve (so a constant speed along it gives a
// continuous velocity and acceleration).
//
//   loop       closed figure-eight, `path_inset_m` inside the plot edge: from
//              the centre up to the +y edge, round the +x half (along the
//              edges, 3 m turns at the corners), diagonally back through the
//              centre, round the −x half the other way, back to the centre.
//              Drives every side and crosses the middle twice per lap (the
//              two diagonals cross at the centre), so the plot is seen from
//              inside and revisited: loop closures are possible. s = 0 is the
//              centre crossing. ~100 m per lap on a 25 m plot (inset 2 m).
//   lawnmower  open: parallel lanes along the longer plot axis, 5–8 m apart,
//              joined by U-turns, `path_inset_m` inside the plot edge.
//   transect   open: a gentle S-curve along the longer axis through the plot
//              centre, from 5 m before the plot edge to 5 m beyond the other.
//
// Construction: corner points → lines joined by circular fillets → dense
// uniform samples → Gaussian smoothing (σ = 1 m, which turns the curvature
// steps where arcs meet lines into smooth ramps) → a cubic spline through the
// samples → resampled at equal arc length → the final uniform cubic spline,
// whose parameter is arc length to ~1e-6.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "forestinv/sim/cubic_spline.hpp"

namespace forestinv::sim {

struct PlannedPath {
  // World x, y (m) against arc length s (m); |d xy/ds| = 1 to ~1e-6. Closed
  // paths are periodic in s with period LengthM().
  UniformCubicSpline<2> xy_of_s;
  bool closed = false;
  double LengthM() const { return xy_of_s.Length(); }
};

// `path`: loop | lawnmower | transect. Throws Error naming platform.path
// (unknown kind) or platform.path_inset_m (the inset leaves no room).
PlannedPath PlanPath(const std::string& path, double plot_size_x_m, double plot_size_y_m,
                     double path_inset_m);

// Points along the path every ~spacing_m (exactly equal arc-length steps);
// both ends included, so for a closed path the last point repeats the first.
std::vector<Eigen::Vector2d> PathPolyline(const PlannedPath& path, double spacing_m);

}  // namespace forestinv::sim
