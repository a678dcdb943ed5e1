#pragma once
// Height above ground: z minus the DEM at the point's XY. Stem detection works
// on these normalised heights (breast height is 1.3 m above the ground, not above
// the map origin).
#include <Eigen/Core>
#include <vector>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/core/raster.hpp"

namespace forestinv::dem {

// height_m[i] = z[i] − DEM bilinear at (x[i], y[i]) (Raster::Sample); NaN where
// the DEM is nodata or the point is outside it. Parallel, thread-count independent.
std::vector<double> HeightAboveGround(const std::vector<Eigen::Vector3d>& points, const Raster& dem);
std::vector<double> HeightAboveGround(const PointCloud& cloud, const Raster& dem);

}  // namespace forestinv::dem
