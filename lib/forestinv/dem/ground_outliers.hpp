#pragma once
// Rejection of ground points that stand out from their neighbourhood: low
// vegetation, stumps, log and rock tops and mixed edge echoes labelled ground
// sit above the terrain, multipath and noise below it. Each point is compared
// with the ground level of its neighbours, a trimmed mean of their heights
// after removing the regional slope (from a trimmed plane over a wider
// window). Taking the slope from the wide window is what lets a point on the
// edge of the data, with neighbours on one side only, be judged: a local plane
// would tilt to pass through a row of raised points and call it a slope.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "forestinv/config/dem_options.hpp"

namespace forestinv::dem {

struct GroundOutlierResult {
  std::vector<Eigen::Vector3d> kept;  // in input order
  size_t rejected_above = 0;          // more than max_above_neighbours_m above the neighbours' level
  size_t rejected_below = 0;          // more than max_below_neighbours_m below it
  size_t unjudged = 0;                // fewer than min_neighbours even 4× wider: kept as they are
};

// Judges every point against the others within neighbour_radius_m (widened up
// to 4× for a point with fewer than min_neighbours), then, in up to two more
// passes, re-judges against the survivors the points near a threshold that
// lost a neighbour.
// Within a pass all verdicts use the same set, so they do not depend on order
// or thread count. Uses neighbour_radius_m, slope_radius_m,
// max_above_neighbours_m, max_below_neighbours_m and min_neighbours of `options`.
GroundOutlierResult RejectGroundOutliers(const std::vector<Eigen::Vector3d>& points,
                                         const config::DemOptions& options);

}  // namespace forestinv::dem
