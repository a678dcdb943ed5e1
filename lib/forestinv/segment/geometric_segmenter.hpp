#pragma once
// The geometric segmenter: labels a point-cloud map (a TLS plot or a SLAM map,
// no scans) into ground / trunk / foliage / other without training data. Used
// for map-input runs and as the baseline the network must beat.
//
//   1. ground (ground_filter.hpp): cell minima judged against a robust local
//      plane; every point's height above that surface;
//   2. local PCA per voxel (voxel_features.hpp);
//   3. trunk (trunk_voxels.hpp): vertical bark-like voxels in the height band,
//      kept when they form tall columns, grown a few voxels;
//   4. the rest: near-ground smooth surfaces (logs, rocks) other, noise under
//      the ground other, everything else above the ground foliage;
//   5. with stem_tracking, every stem followed into the crown and down to its
//      foot (stem_tracking.hpp);
//   6. with debris, logs and rocks found as solid bumps over a fine ground
//      surface among the ground and other points (debris.hpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/core/point_cloud.hpp"

namespace forestinv::segment {

struct SegmentStats {
  size_t points = 0;
  size_t class_points[5] = {};  // by SemanticClass value
  size_t ground_cells = 0, seed_cells = 0;
  size_t voxels = 0;
  size_t fine_voxels = 0;  // dense voxels judged again at the fine scale
  size_t trunk_seed_voxels = 0, trunk_pieces = 0, trunk_pieces_kept = 0, trunk_grown_voxels = 0;
  double elapsed_s = 0;
  // Wall-clock time of each step (s).
  double ground_s = 0, voxels_s = 0, features_s = 0, trunk_s = 0, labels_s = 0, tracking_s = 0;
  size_t tracked_stems = 0, tracked_points = 0;  // stem tracking: seeds followed, points made trunk
  size_t debris_pieces = 0, debris_points = 0;    // logs and rocks found, points made other
  double debris_s = 0;
};

// One SemanticClass value per point of `map`. Throws Error when the options
// fail Check(). Parallel (TBB); the labels do not depend on the thread count.
// When `height_above_ground_m` is given it receives each point's height above
// the provisional ground (NaN where there is none).
std::vector<uint8_t> SegmentGeometric(const PointCloud& map, const config::SegmentOptions& options,
                                      SegmentStats* stats = nullptr,
                                      std::vector<float>* height_above_ground_m = nullptr);

}  // namespace forestinv::segment
