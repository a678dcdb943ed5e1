#pragma once
// Rejection of ground points that stand out from their neighbourhood: low
// vegetation, stumps, log and rock tops labelled ground sit above the terrain,
// multipath and noise below it. Each point is compared with the lower-envelope
// plane of its neighbours, a least-squares plane refitted with the points too
// far above (or below) it trimmed, so that the outliers in the neighbourhood
// do not lift the reference the point is judged against. A plane rather than a
// median keeps points on a 20° slope from looking high at the plot edge.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "forestinv/config/dem_options.hpp"

namespace forestinv::dem {

struct GroundOutlierResult {
  std::vector<Eigen::Vector3d> kept;  // in input order
  size_t rejected_above = 0;          // more than max_above_neighbours_m above the envelope
  size_t rejected_below = 0;          // more than max_below_neighbours_m below it
  size_t unjudged = 0;                // fewer than min_neighbours neighbours: kept as they are
};

// Judges every point against the others (never against a partly filtered set),
// so the verdicts do not depend on order or thread count. Uses
// neighbour_radius_m, max_above_neighbours_m, max_below_neighbours_m and
// min_neighbours of `options`.
GroundOutlierResult RejectGroundOutliers(const std::vector<Eigen::Vector3d>& points,
                                         const config::DemOptions& options);

}  // namespace forestinv::dem
