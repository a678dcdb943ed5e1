#pragma once
// Labelled scans for training and evaluating the range-image network: a
// simulated survey folder (its survey log and the truth_labels.bag beside it,
// scan for scan), a SemanticKITTI sequence folder (velodyne/*.bin with
// labels/*.label, classes mapped to ours by a table), or a folder of labelled
// point-cloud scans (*.pcd, *.las, *.ply, one scan per file in the
// sensor's frame, taken in name order, labelled by a `label` field of our
// classes or a LAS classification: segment/map_labels.hpp).
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "forestinv/config/input_options.hpp"
#include "forestinv/core/point_cloud.hpp"

namespace forestinv::pipeline {

struct LabelledScan {
  int64_t stamp_ns = 0;
  PointCloud scan;              // LiDAR frame, with "intensity" and "ring" when the log has them
  std::vector<uint8_t> label;   // SemanticClass per point
};

// SemanticKITTI's raw label ids → our classes (ground: road, parking,
// sidewalk, other-ground, terrain; trunk: trunk and pole; foliage:
// vegetation; unlabelled: 0, 1 (outlier); everything else other).
std::map<uint32_t, uint8_t> DefaultKittiClassMap();
// "40:ground,71:trunk,..." → overrides of DefaultKittiClassMap(); Error on a bad entry.
std::map<uint32_t, uint8_t> ParseKittiClassMap(const std::string& text);

// How to read a log of per-scan labels (truth_labels.bag): its one
// PointCloud2 topic, no IMU, GNSS or point times; the rest from `input`.
config::InputOptions ScanLabelLogInput(const config::InputOptions& input);

// What kind of labelled source `path` is: "simulated", "semantickitti" or "clouds";
// throws Error naming the path when it is neither.
std::string LabelledSourceKind(const std::string& path);

// Calls on_scan for every stride-th labelled scan of the source, in order.
// `input` chooses topics and the minimum range for logs. Throws Error naming
// the file when the survey and its labels disagree (a scan without labels,
// different point counts).
void ReadLabelledScans(const std::string& path, const config::InputOptions& input, int stride,
                       const std::map<uint32_t, uint8_t>& kitti_classes,
                       const std::function<void(const LabelledScan&)>& on_scan);

// How many scans the source has (before the stride), for progress and splits.
size_t CountLabelledScans(const std::string& path, const config::InputOptions& input);

}  // namespace forestinv::pipeline
