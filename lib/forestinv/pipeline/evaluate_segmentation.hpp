#pragma once
// `forestinv evaluate segmentation`: the range-image network's per-point
// labels on labelled scans (labelled_scans.hpp) against their truth, with the
// SemanticKITTI scores (eval/segmentation_metrics.hpp), and its speed. For a
// simulated folder with truth_map.pcd (every scan's points placed with the
// true poses) the geometric segmenter can be scored on the same points, the
// baseline the network has to beat.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "forestinv/config/input_options.hpp"
#include "forestinv/config/segment_options.hpp"
#include "forestinv/eval/segmentation_metrics.hpp"
#include "forestinv/eval/trajectory_metrics.hpp"

namespace forestinv::pipeline {

struct SegmentationEvalJob {
  std::vector<std::string> sources;
  std::string model_path;
  int stride = 1;               // every n-th scan
  config::InputOptions input;
  std::string kitti_class_map;  // overrides, "id:class,..."
  int threads = 1;
  // One simulated source with truth_map.pcd: also score the fused map labels
  // (needs every scan: stride 1, and no point dropped by range).
  bool fuse_on_truth_map = false;
  double fusion_voxel_m = 0.08, fusion_range_scale_m = 15.0;
  // Of the refinement of the fused labels (network_trunk_confirm, stem_tracking).
  config::SegmentOptions segment;
};

struct SegmentationEvalResult {
  eval::SegmentationMetrics metrics;  // per scan point, as labelled from its own scan
  // With fuse_on_truth_map: every truth-map point labelled by the votes of all
  // scans (segment/label_fusion.hpp) placed with the true poses — what the
  // segment stage makes of a survey when the odometry is exact.
  bool fused = false;
  eval::SegmentationMetrics fused_metrics;
  std::vector<uint8_t> fused_labels;  // per truth-map point
  // The fused labels refined with the map's geometry as the segment stage
  // does (segment/network_refinement.hpp).
  eval::SegmentationMetrics refined_metrics;
  std::vector<uint8_t> refined_labels;
  size_t scans = 0;
  double ms_per_scan_median = 0, ms_per_scan_p95 = 0;
};

SegmentationEvalResult EvaluateNetworkOnScans(const SegmentationEvalJob& job);

// The geometric segmenter on a simulated folder's truth_map.pcd against its
// labels. Throws Error naming the folder when it has no truth map.
// A simulated folder's truth map written to `path` (PCD, LAS or PLY by
// extension) with one more u8 field per entry of `classes` (a class per
// truth-map point) beside its true `label`: where a segmenter goes wrong.
void WriteTruthMapWithClasses(const std::string& sim_folder, const std::string& path,
                              const std::vector<std::pair<std::string, std::vector<uint8_t>>>& classes);

// With `labels`, also its class for every truth-map point.
eval::SegmentationMetrics EvaluateGeometricOnTruthMap(const std::string& sim_folder,
                                                      const config::SegmentOptions& options,
                                                      std::vector<uint8_t>* labels = nullptr);

// The segment stage's labelled map of a run on a simulated survey
// (work_dir/segment/map.pcd) against the simulator's truth: each map point
// takes the class of the nearest truth-map point within max_distance_m,
// after the run's trajectory (work_dir/odometry/trajectory.tum, when there
// is one) is aligned to the survey's (Umeyama, SE(3)); points with none that
// near are not scored (counted). What the stage really wrote, odometry
// errors and voxelisation included, where the fused evaluation above has
// the true poses and every raw point.
struct StageMapEvalResult {
  eval::SegmentationMetrics metrics;
  size_t map_points = 0, matched = 0, unmatched = 0;
  bool aligned = false;  // the trajectories were aligned
  double ate_rmse_m = 0;  // of that alignment
};
// With `labelled_map_out`, also the stage's map written there (PCD, LAS or
// PLY by extension), moved into the truth's frame, with the matched truth
// point's class and tree in `truth` and `truth_tree_id` fields (0 and −1
// where none was near).
// Throws Error naming the file when the map, its labels, the truth map or a
// trajectory is missing or unreadable, or max_distance_m is not > 0.
StageMapEvalResult EvaluateStageMapOnTruth(const std::string& sim_folder, const std::string& work_dir,
                                           double max_distance_m, const std::string& labelled_map_out = "");

// The poses of a TUM trajectory file, for eval::EvaluateTrajectory (also
// `evaluate trajectory` and `evaluate inventory`). Throws Error naming the
// file when it cannot be read or holds no pose.
std::vector<eval::TimedPose> ReadTimedPoses(const std::string& path);

}  // namespace forestinv::pipeline
