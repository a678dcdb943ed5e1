#pragma once
// Thinning of ground points to the lowest one per small square cell: a TIN
// vertex every ~0.1 m is ample for a 0.5 m DEM, and of the returns in a cell
// the lowest is the one least likely to be litter, grass or a low branch.
#include <Eigen/Core>
#include <vector>

namespace forestinv::dem {

// The lowest point of every occupied cell of size `cell_m` (cells aligned to
// multiples of cell_m in world coordinates), ordered by cell (south to north,
// west to east). Ties in z go to the lowest input index; points with a
// non-finite coordinate are ignored. Parallel; the result does not depend on
// the thread count. Throws Error unless cell_m > 0.
std::vector<Eigen::Vector3d> ThinLowest(const std::vector<Eigen::Vector3d>& points, double cell_m);

}  // namespace forestinv::dem
