#pragma once
// The cluster stage's algorithm: trunk points of a labelled, height-normalised
// map → one cluster per stem with a stable tree_id.
//
//  1. Band: points labelled trunk (SemanticClass::kTrunk) with height_m in
//     [band_min_height_m, band_max_height_m].
//  2. DBSCAN (eps_m, min_points) of the band in world coordinates (dbscan.hpp).
//  3. Split clusters that hold touching stems (stem_split.hpp).
//  4. Merge pieces of one stem broken along its axis by occlusion (stem_merge.hpp).
//  5. Discard, in this order: stems whose lowest point is higher above ground
//     than max_base_height_m (the paper's rule: branches and crown pieces float),
//     stems spanning less than min_height_span_m (shrubs called trunk), then
//     stems with fewer than min_cluster_points points.
//  6. Tree ids 1..N in order of the stems' base position: x, then y, then the
//     smallest point index (a tie-break for identical positions). The ids follow
//     from the input alone, whatever the thread count.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/cluster_options.hpp"
#include "forestinv/core/point_cloud.hpp"

namespace forestinv::trees {

struct StemCluster {
  int32_t tree_id = -1;                 // 1..N
  std::vector<uint32_t> point_indices;  // into the input map, ascending
  // Where the stem meets the ground: the section centre of its lowest
  // base_slice_m (cluster_axis.hpp; the centroid when no circle fits), carried
  // along the axis down to the ground under those points (mean z − height_m).
  Eigen::Vector3d base_xyz_m = Eigen::Vector3d::Zero();
  // PCA axis of all its points, unit, z ≥ 0 (vertical for a piece too short to tell).
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitZ();
  size_t num_points = 0;
  double min_height_m = 0, max_height_m = 0;  // extent above ground
};

struct StemClusterStats {
  size_t band_points = 0;        // trunk points in the height band
  size_t noise_points = 0;       // band points DBSCAN left unclustered
  size_t clusters_found = 0;     // DBSCAN clusters
  size_t splits = 0;             // stems added by splitting clusters
  size_t merges = 0;             // pieces joined onto another piece of their stem
  size_t discarded_high = 0;     // stems whose lowest point was above max_base_height_m
  size_t discarded_short = 0;    // stems spanning less than min_height_span_m
  size_t discarded_small = 0;    // stems with fewer than min_cluster_points
  size_t stems = 0;              // clusters kept
};

struct StemClusterResult {
  std::vector<StemCluster> stems;       // ordered by tree_id
  std::vector<int32_t> point_tree_id;   // per map point: its stem's tree_id, −1 for none
  StemClusterStats stats;
};

// `map` needs the fields "label" and "height_m". Throws Error when one is
// missing or options fail Check() (the message names "cluster.<key>").
StemClusterResult ClusterStems(const PointCloud& map, const config::ClusterOptions& options);

}  // namespace forestinv::trees
