#pragma once
// The fit-dbh algorithm for one stem, from its trunk points:
//   1. the local ground under the stem: a plane through z − height_m of its points;
//   2. the stem axis: circles in slices from axis_min_height_m to
//      axis_max_height_m, a straight line through their centres, repeated
//      with slices cut perpendicular to that line (stem_axis_fit.hpp) — a
//      horizontal cut through a leaning stem is an ellipse, not its section;
//   3. DBH slices perpendicular to the axis at breast_height_m + each of
//      slice_offsets_m along it (breast height measured along the axis from
//      where it meets the ground, as a tape is placed on a leaning stem);
//   4. the taper check (taper_check.hpp): a straight taper line through the
//      slice radii, slices off it rejected;
//   5. the consistent slices refitted as one section with a shared ellipse
//      (stem_section_fit.hpp, unless elliptic_section is off), each slice's
//      radius corrected for the fit's second-order bias under LiDAR range
//      noise (circle_bias.hpp), and the taper line through those radii.
// DBH is the perimeter / π of the section with the taper line's radius at
// breast height — the diameter a tape reads (trees.csv's truth is the same:
// girth of the convex cross-section along the axis / π). The taper line's
// value rather than the breast-height slice alone: with slices spread evenly
// around breast height it is the weighted mean of every consistent slice (√5
// less noise from five), and it equals the breast-height slice when the stem
// tapers linearly over ±0.2 m, which it does to a fraction of a millimetre.
//
// Quality, first failing rule wins:
//   "few_points"          fewer than min_points points in (or min_slices slices of) the DBH zone
//   "no_convergence"      no DBH slice gave a circle
//   "partial_arc"         the slices' inliers span less than min_arc_coverage_deg on average
//   "inconsistent_taper"  fewer than min_slices slices agree with one taper line
//   "poor_fit"            inlier RMSE above max_rmse_m
//   "ok"
// dbh_m is the best estimate whenever any slice gave a circle (so a
// "partial_arc" stem still has a value); NaN otherwise.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"
#include "forestinv/core/point_cloud.hpp"

namespace forestinv::trees {

struct StemFit {
  int32_t tree_id = -1;
  bool ok = false;      // quality == "ok"
  std::string quality;  // see above
  std::string reason;   // the figures behind the quality, for people
  double dbh_m = std::numeric_limits<double>::quiet_NaN();
  // Stem centre at breast height, on the axis, world frame. Also for a stem
  // without a DBH: the axis at breast height, or the centroid of its points
  // when no axis could be estimated (NaN only for a tree with no points).
  Eigen::Vector3d breast_height_centre_m =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Where the stem axis meets the ground.
  Eigen::Vector3d base_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitZ();  // unit, upwards
  double lean_deg = 0;                                        // axis angle from the vertical
  double rmse_m = std::numeric_limits<double>::quiet_NaN();   // inlier RMSE over the slices used
  double ellipticity = 0;       // 1 − minor/major of the fitted section (0 for circles)
  double arc_coverage_deg = 0;  // mean inlier arc coverage of the slices used
  int num_points = 0;           // points in the slices used
  int num_inliers = 0;          // their inliers
  int slices_used = 0;          // DBH slices that passed the taper check
  // Tree height above the ground (tree_height.hpp fills it); NaN until then.
  double height_m = std::numeric_limits<double>::quiet_NaN();
};

// One stem's points: indices into the map (its trunk cluster).
struct StemPoints {
  int32_t tree_id = -1;
  std::vector<uint32_t> point_indices;
};

// Fits one stem. `map` needs the field "height_m" (height above the DEM);
// when it has "label", only trunk points (SemanticClass::kTrunk) are used.
// The result depends only on the inputs and `seed` (RANSAC). Throws Error
// when height_m is missing, an index is out of range, or options fail Check().
StemFit FitStem(const PointCloud& map, const std::vector<uint32_t>& point_indices, int32_t tree_id,
                const config::FitDbhOptions& options, uint64_t seed);

// Every stem, in parallel (TBB) over stems; the same as calling FitStem on
// each in order, whatever the thread count (each stem's RANSAC is seeded from
// `seed` and its tree_id).
std::vector<StemFit> FitStems(const PointCloud& map, const std::vector<StemPoints>& stems,
                              const config::FitDbhOptions& options, uint64_t seed);

}  // namespace forestinv::trees
