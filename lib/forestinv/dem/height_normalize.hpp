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

// The DEM grown into its nodata cells, for height normalisation only: ground
// hidden by understory or far from a low sensor is still under the stems that
// were seen there. Ring by ring outwards from the data, each nodata cell next
// to known cells takes the value of a least-squares plane through the known
// cells of its 5 × 5 window (a slope continues, no steps under a stem), up to
// max_distance_m from the data; cells farther stay nodata. `filled_cells` (optional) receives how many
// cells were filled.
Raster ExtendIntoNodata(const Raster& dem, double max_distance_m, size_t* filled_cells = nullptr);

}  // namespace forestinv::dem
