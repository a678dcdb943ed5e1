#pragma once
// Tree height: the top of a tree's points above the DEM. Crown points
// (foliage, and trunk points above the clustered stem band) belong to no
// cluster, so each is given to the nearest stem axis — horizontal distance
// at the point's own height, the axis extrapolated along its lean — within
// crown_radius_m. The height is a high percentile (height_percentile, 99.5 %)
// of the heights of the stem's points and its crown points: the maximum
// would be set by one stray return (a bird, a neighbour's branch, a mixed
// echo above the crown), a percentile needs a few hundred of them.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/trees/stem_fit.hpp"

namespace forestinv::trees {

// Where a stem stands, for the crown assignment: its axis through base_m
// (on the ground) along a unit direction.
struct StemAxisPosition {
  Eigen::Vector3d base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

// The axis of each fit; for a fit without one (no base: few points) a
// vertical axis through the mean of the stem's points.
std::vector<StemAxisPosition> StemAxisPositions(const PointCloud& map, const std::vector<StemPoints>& stems,
                                                const std::vector<StemFit>& fits);

// For each of `crown_indices` (points of `map`, which needs "height_m"): the
// index into `axes` of the nearest stem axis within crown_radius_m, −1 for
// none (ties go to the lower index). Parallel over points; the result does
// not depend on the thread count.
std::vector<int> AssignCrownPoints(const PointCloud& map, const std::vector<uint32_t>& crown_indices,
                                   const std::vector<StemAxisPosition>& axes, double crown_radius_m);

struct TreeHeight {
  int32_t tree_id = -1;
  double height_m = std::numeric_limits<double>::quiet_NaN();  // NaN: no points with a height
  int num_points = 0;                                          // the stem's own points with a height
  int num_crown_points = 0;                                    // crown points assigned to it
};

// One TreeHeight per stem (same order as `stems` and `fits`). Throws Error
// when the map has no height_m, sizes differ or an index is out of range.
std::vector<TreeHeight> EstimateTreeHeights(const PointCloud& map, const std::vector<StemPoints>& stems,
                                            const std::vector<StemFit>& fits,
                                            const std::vector<uint32_t>& crown_indices,
                                            const config::FitDbhOptions& options);

// The p-th percentile (0 < p ≤ 100) of `values`, linear between order
// statistics (p = 100 is the maximum). NaN when empty. Reorders `values`.
double Percentile(std::vector<double>* values, double p);

}  // namespace forestinv::trees
