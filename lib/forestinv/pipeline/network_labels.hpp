#pragma once
// The segment stage's network path for a survey log: find the model for the
// log's sensor, label every (stride-th) scan of the log with it, place the
// labelled points in the map with the odometry trajectory (each point at its
// own time, poses interpolated between the scan-end poses, as the odometry
// deskews), and fuse the votes into the odometry map's points.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/config/config.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/segment/range_segmenter.hpp"

namespace forestinv::pipeline {

// The model the network path would use for this log: segment.model when set,
// else models/<sensor>.pt in the shipped model folders, the sensor from
// segment.sensor or detected from the log's point layout. `path` is empty and
// `why` says why when there is none.
struct ModelChoice {
  std::string path;
  std::string sensor;  // the log's sensor ("" when unknown)
  std::string why;
};
ModelChoice FindSegmentationModel(const config::Config& config, const std::string& log_path);

// The folders searched for shipped models, in order: $FORESTINV_MODELS_DIR,
// <binary>/../models, the source tree's models/.
std::vector<std::string> ModelDirs();

// "mid360", "vlp16", "os1-64" from a reader's point-time description ("" when unknown).
std::string SensorOfPointLayout(const std::string& point_time_convention);

// The network of `model` with config.segment's options on `threads` threads.
// Throws Error naming the model when it was trained for another sensor than
// the log's (model.sensor, when known).
segment::RangeSegmenter OpenSegmenter(const ModelChoice& model, const config::Config& config, int threads);

struct NetworkLabels {
  std::vector<uint8_t> labels;  // one SemanticClass per map point
  nlohmann::json metrics;       // scans labelled, ms per scan, votes, unvoted points
  std::vector<std::string> warnings;
};

// Labels `map` (the odometry map, in the trajectory's frame). imu_from_lidar
// from input.imu_from_lidar_xyz_qxyzw. Throws Error naming the model or log,
// also when the model was trained for another sensor than the log's.
// With a non-empty scan_labels_dir (an existing folder) every labelled scan
// is also written there as NNNNNN.pcd: the scan in the sensor's frame with
// `label` and `confidence` fields (segment.write_scan_labels).
NetworkLabels LabelMapWithNetwork(const PointCloud& map, const std::string& log_path,
                                  const std::vector<io::StampedPose>& trajectory, const config::Config& config,
                                  const ModelChoice& model, int threads, const std::string& scan_labels_dir = "");

}  // namespace forestinv::pipeline
