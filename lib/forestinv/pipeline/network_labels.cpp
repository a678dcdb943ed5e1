#include "forestinv/pipeline/network_labels.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/core/xyz_qxyzw.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/odometry/deskew.hpp"
#include "forestinv/pipeline/sensor_presets.hpp"
#include "forestinv/segment/label_fusion.hpp"
#include "forestinv/segment/range_segmenter.hpp"

namespace forestinv::pipeline {
namespace fs = std::filesystem;
namespace {

// The body pose at stamp_ns, interpolated (linear position, slerp rotation)
// between the trajectory's poses around it; held at the ends.
class PoseInterpolator {
 public:
  explicit PoseInterpolator(const std::vector<io::StampedPose>& poses) : poses_(poses) {}
  Eigen::Isometry3d At(int64_t stamp_ns) const { return io::PoseAt(poses_, stamp_ns); }
  // Whether the scan ending at end_ns was placed by the odometry (its pose is in the trajectory).
  bool HasPoseNear(int64_t end_ns) const {
    const auto it = std::lower_bound(poses_.begin(), poses_.end(), end_ns - kToleranceNs,
                                     [](const io::StampedPose& p, int64_t t) { return p.stamp_ns < t; });
    return it != poses_.end() && it->stamp_ns <= end_ns + kToleranceNs;
  }

 private:
  static constexpr int64_t kToleranceNs = 1'000'000;  // TUM stamps are exact; allow 1 ms
  const std::vector<io::StampedPose>& poses_;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<std::string> ModelDirs() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("FORESTINV_MODELS_DIR"); env && *env) dirs.emplace_back(env);
  if (const std::string exe_dir = ExecutableDir(); !exe_dir.empty()) {
    dirs.push_back((fs::path(exe_dir) / ".." / "models").lexically_normal().string());
  }
  dirs.emplace_back(FORESTINV_MODELS_DIR);
  return dirs;
}

std::string SensorOfPointLayout(const std::string& convention) {
  if (convention.rfind("livox", 0) == 0) return "mid360";
  if (convention.rfind("velodyne", 0) == 0) return "vlp16";
  if (convention.rfind("ouster", 0) == 0) return "os1-64";
  return "";
}

ModelChoice FindSegmentationModel(const config::Config& config, const std::string& log_path) {
  const config::SegmentOptions& o = config.segment;
  ModelChoice choice;
  choice.sensor = o.sensor;
  std::string layout;
  if (choice.sensor == "auto") {
    auto reader = io::OpenSurvey(log_path, config.input);
    layout = reader->Summary().point_time_convention;
    choice.sensor = SensorOfPointLayout(layout);
  }
  if (!o.model.empty()) {
    if (!fs::is_regular_file(o.model)) throw Error("segment.model: " + o.model + ": model file not found");
    choice.path = o.model;
    return choice;
  }
  if (choice.sensor.empty()) {
    choice.why = log_path + ": the sensor is not known from its point layout (" + layout +
                 "); set segment.sensor or segment.model";
    return choice;
  }
  for (const std::string& dir : ModelDirs()) {
    const fs::path p = fs::path(dir) / (choice.sensor + ".pt");
    if (fs::is_regular_file(p)) {
      choice.path = p.lexically_normal().string();
      return choice;
    }
  }
  choice.why = "no shipped model for sensor " + choice.sensor + " (no " + choice.sensor + ".pt in " +
               ModelDirs().back() + " or the other model folders); set segment.model";
  return choice;
}

segment::RangeSegmenter OpenSegmenter(const ModelChoice& model, const config::Config& config, int threads) {
  segment::RangeSegmenterOptions options;
  options.min_points = static_cast<size_t>(config.segment.network_min_points);
  options.threads = std::max(1, threads);
  segment::RangeSegmenter segmenter(model.path, options);
  // A network sees a sensor's own scan pattern; another sensor's scans look
  // nothing like its training data.
  if (!model.sensor.empty() && segmenter.meta().sensor != model.sensor) {
    throw Error(fmt::format("{}: model is for sensor {}, but the log's sensor is {} (segment.sensor / its point layout)",
                            model.path, segmenter.meta().sensor, model.sensor));
  }
  return segmenter;
}

NetworkLabels LabelMapWithNetwork(const PointCloud& map, const std::string& log_path,
                                  const std::vector<io::StampedPose>& trajectory, const config::Config& config,
                                  const ModelChoice& model, int threads, const std::string& scan_labels_dir) {
  if (trajectory.size() < 2) throw Error("segment: the odometry trajectory has fewer than two poses");
  const config::SegmentOptions& o = config.segment;
  const std::string& model_path = model.path;
  const segment::RangeSegmenter segmenter = OpenSegmenter(model, config, threads);
  segment::LabelFusionOptions fusion_options;
  fusion_options.voxel_m = o.fusion_voxel_m;
  fusion_options.range_scale_m = o.fusion_range_scale_m;
  segment::LabelFusion fusion(fusion_options);
  const PoseInterpolator poses(trajectory);
  const Eigen::Isometry3d imu_from_lidar = IsometryFromXyzQxyzw(config.input.imu_from_lidar_xyz_qxyzw);

  auto reader = io::OpenSurvey(log_path, config.input);
  uint64_t expected = 0;
  for (const auto& t : reader->Summary().topics) {
    if (t.name == reader->Summary().lidar_topic) expected = t.message_count;
  }
  Progress progress("segment", expected, "scans");
  std::vector<double> ms;
  size_t scans = 0, labelled = 0, too_few = 0, off_trajectory = 0, points = 0;
  io::LogMessage m;
  while (reader->Next(&m)) {
    if (m.kind != io::LogMessage::Kind::kScan) continue;
    progress.Advance();
    const size_t index = scans++;
    if (index % static_cast<size_t>(o.network_scan_stride) != 0) continue;
    const Scan& scan = m.scan;
    const int64_t end_ns = odometry::ScanEndStamp(scan);
    // Scans the odometry skipped (before its initialisation) have no pose and no map points.
    if (!poses.HasPoseNear(end_ns)) {
      ++off_trajectory;
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    const segment::ScanLabels labels = segmenter.Label(scan.cloud);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (labels.too_few_points) {
      ++too_few;
      continue;
    }
    const size_t n = scan.cloud.size();
    const PointField* time = scan.cloud.FindField(fields::kTimeOffsetNs);
    std::vector<Eigen::Vector3d> in_map(n);
    std::vector<float> range(n);
    for (size_t i = 0; i < n; ++i) {
      const int64_t t = scan.stamp_ns + (time ? static_cast<int64_t>(time->values[i]) : 0);
      in_map[i] = poses.At(t) * imu_from_lidar * scan.cloud.xyz[i];
      range[i] = static_cast<float>(scan.cloud.xyz[i].norm());
    }
    fusion.AddScan(in_map, labels.label, labels.confidence, range);
    if (!scan_labels_dir.empty()) {
      PointCloud labelled_scan = scan.cloud;
      std::vector<double>& label = labelled_scan.AddField("label", FieldType::kUInt8);
      std::vector<double>& confidence = labelled_scan.AddField("confidence", FieldType::kFloat32);
      for (size_t i = 0; i < n; ++i) {
        label[i] = labels.label[i];
        confidence[i] = labels.confidence[i];
      }
      io::WritePointCloud(fmt::format("{}/{:06d}.pcd", scan_labels_dir, index), labelled_scan);
    }
    ++labelled;
    points += n;
  }
  progress.Finish();
  if (labelled == 0) throw Error(log_path + ": no scan of the log could be labelled (none lies on the trajectory)");

  NetworkLabels out;
  size_t unvoted = 0;
  out.labels = fusion.Labels(map.xyz, &unvoted);
  out.metrics = {{"model", model_path},
                 {"model_sensor", segmenter.meta().sensor},
                 {"projection", segmenter.meta().spec.Describe()},
                 {"scans_in_log", scans},
                 {"scans_labelled", labelled},
                 {"scans_too_few_points", too_few},
                 {"scans_without_pose", off_trajectory},
                 {"points_voted", points},
                 {"vote_voxels", fusion.voxels()},
                 {"map_points_unvoted", unvoted},
                 {"network_ms_per_scan_median", Median(ms)}};
  if (too_few > 0) {
    out.warnings.push_back(fmt::format("{} scans had fewer than {} points and were labelled other", too_few,
                                       o.network_min_points));
  }
  if (unvoted > map.size() / 100) {
    out.warnings.push_back(fmt::format("{} map points had no labelled scan point near them (labelled other)", unvoted));
  }
  return out;
}

}  // namespace forestinv::pipeline
