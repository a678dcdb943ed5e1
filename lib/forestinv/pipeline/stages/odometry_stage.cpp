#include "forestinv/pipeline/stages/odometry_stage.hpp"

#include <fmt/format.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/core/xyz_qxyzw.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/csv_writer.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/odometry/lidar_inertial_odometry.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/pipeline/network_labels.hpp"
#include "forestinv/pipeline/work_dir.hpp"
#include "forestinv/segment/range_segmenter.hpp"

namespace forestinv::pipeline {
namespace {

// odometry.scan_labels naming the segmentation network rather than a log.
constexpr const char* kNetworkLabels = "network";

void WriteDiagnostics(const std::string& path, const std::vector<odometry::ScanDiagnostics>& diagnostics) {
  io::CsvWriter csv(path, {"scan_index", "stamp_s", "raw_points", "registered_points", "inliers",
                           "rms_residual_m", "degeneracy", "iterations", "converged", "time_ms", "map_points",
                           "output_map_voxels"});
  for (const auto& d : diagnostics) {
    csv.Add(static_cast<int64_t>(d.scan_index))
        .Add(io::FormatStampSeconds(d.stamp_ns))
        .Add(d.raw_points)
        .Add(d.registered_points)
        .Add(d.inliers)
        .Add(d.rms_residual_m, 4)
        .Add(d.degeneracy, 1)
        .Add(d.iterations)
        .Add(d.converged)
        .Add(d.time_ms, 2)
        .Add(d.map_points)
        .Add(d.output_map_voxels);
    csv.EndRow();
  }
  csv.Close();
}

// Every loop candidate and its verdict: where loops closed, and why others did not.
void WriteLoops(const std::string& path, const odometry::OdometryResult& r) {
  io::CsvWriter csv(path, {"earlier_keyframe", "later_keyframe", "earlier_stamp_s", "later_stamp_s", "distance_m",
                           "inlier_fraction", "rms_m", "min_constraint", "correction_m", "iterations", "accepted",
                           "verdict"});
  for (const auto& loop : r.loops) {
    csv.Add(loop.earlier)
        .Add(loop.later)
        .Add(io::FormatStampSeconds(r.keyframes[loop.earlier].stamp_ns))
        .Add(io::FormatStampSeconds(r.keyframes[loop.later].stamp_ns))
        .Add(loop.guess_distance_m, 3)
        .Add(loop.registration.inlier_fraction, 3)
        .Add(loop.registration.rms_m, 4)
        .Add(loop.registration.min_constraint, 3)
        .Add(loop.correction_m, 4)
        .Add(loop.registration.iterations)
        .Add(loop.accepted)
        .Add(loop.verdict);
    csv.EndRow();
  }
  csv.Close();
}

// Where the map frame sits on the Earth, from the log's GNSS fixes: the
// east-north-up frame's origin (the first usable fix, WGS84) and the map
// frame's pose in it, or why there is none. Written for every run, so a
// later stage or a user's script can tell "no GNSS" from "not run".
nlohmann::json GeoreferenceJson(const odometry::OdometryResult& r, const std::string& gnss_topic) {
  const odometry::GnssObservations& g = r.gnss;
  const odometry::GnssAlignment& a = r.georeference;
  nlohmann::json j;
  j["georeferenced"] = a.valid;
  j["gnss_topic"] = gnss_topic;
  j["fixes"] = g.fixes;
  j["fixes_used"] = g.observations.size();
  j["fixes_dropped"] = {{"no_fix", g.dropped_no_fix}, {"sigma_too_large", g.dropped_sigma},
                        {"outside_trajectory", g.dropped_outside}};
  if (!a.valid) {
    j["reason"] = gnss_topic.empty() ? "the log has no GNSS (NavSatFix) topic"
                  : g.observations.empty() ? "no usable GNSS fix during the trajectory"
                                           : a.why_not;
    return j;
  }
  const Eigen::Quaterniond q(a.enu_from_map.linear());
  const Eigen::Vector3d t = a.enu_from_map.translation();
  j["frame"] = "map frame -> east-north-up (ENU) tangent frame at the origin, WGS84";
  j["origin"] = {{"latitude_deg", g.origin.latitude_deg},
                 {"longitude_deg", g.origin.longitude_deg},
                 {"ellipsoidal_height_m", g.origin.altitude_m}};
  j["enu_from_map_xyz_qxyzw"] = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  j["map_heading_deg"] = std::atan2(a.enu_from_map.linear()(1, 0), a.enu_from_map.linear()(0, 0)) * 180.0 / M_PI;
  j["in_pose_graph"] = r.gnss_in_graph;
  j["fit"] = {{"observations", a.used},
              {"outliers", a.outliers},
              {"residual_rms_horizontal_m", a.rms_horizontal_m},
              {"residual_rms_vertical_m", a.rms_vertical_m},
              {"extent_m", a.extent_m}};
  return j;
}

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(fraction * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

class OdometryStage : public Stage {
 public:
  std::string_view Name() const override { return "odometry"; }
  std::string_view Description() const override {
    return "LiDAR-inertial odometry: trajectory, keyframes, voxelised map and per-scan diagnostics";
  }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {kLogInput}; }
  bool AppliesTo(InputKind kind) const override { return kind == InputKind::kSurveyLog; }
  std::vector<std::string> Outputs() const override {
    return {"odometry/trajectory.tum", "odometry/keyframes.tum", "odometry/map.pcd", "odometry/map.las",
            "odometry/diagnostics.csv", "odometry/loops.csv", "odometry/georeference.json"};
  }
  nlohmann::json Params(const config::Config& config) const override {
    nlohmann::json params = {{"input", config.ToJson()["input"]}, {"odometry", config.ToJson()["odometry"]}};
    // The network's labels depend on which model it is.
    if (config.odometry.scan_labels == kNetworkLabels) {
      params["segment_model"] = {{"model", config.segment.model}, {"sensor", config.segment.sensor}};
    }
    return params;
  }
  // 2: loop closure and pose graph; 3: GNSS georeference; 4: map.las, the map's gps_time and ring.
  // 5: diagnostics.csv's output_map_voxels.
  int Version() const override { return 5; }

  StageResult Run(const StageContext& context) const override {
    const config::OdometryOptions& options = context.config->odometry;
    auto reader = io::OpenSurvey(context.log_path, context.config->input);
    uint64_t expected_scans = 0;
    for (const auto& t : reader->Summary().topics) {
      if (t.name == reader->Summary().lidar_topic) expected_scans = t.message_count;
    }
    // Semantic feedback: labels from a log, or from the segmentation network scan by scan.
    std::unique_ptr<io::SurveyReader> label_log;
    std::unique_ptr<segment::RangeSegmenter> network;
    odometry::ScanLabeller labeller;
    std::vector<double> network_ms;
    if (options.scan_labels == kNetworkLabels) {
      const ModelChoice model = FindSegmentationModel(*context.config, context.log_path);
      if (model.path.empty()) throw Error("odometry.scan_labels = network: " + model.why);
      try {
        network = std::make_unique<segment::RangeSegmenter>(OpenSegmenter(model, *context.config, context.threads));
      } catch (const Error& e) {
        throw Error(std::string("odometry.scan_labels = network: ") + e.what());
      }
      labeller = [&, scan_index = size_t{0}](Scan* scan) mutable {
        if (scan_index++ % static_cast<size_t>(options.scan_labels_stride) != 0) return;
        const auto start = std::chrono::steady_clock::now();
        const segment::ScanLabels labels = network->Label(scan->cloud);
        network_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        if (labels.too_few_points) return;
        std::vector<double>& field = scan->cloud.AddField(fields::kLabel, FieldType::kUInt8);
        for (size_t i = 0; i < field.size(); ++i) field[i] = labels.label[i];
      };
    } else if (!options.scan_labels.empty()) {
      if (!std::filesystem::exists(options.scan_labels)) {
        throw Error("odometry.scan_labels: " + options.scan_labels + ": no such file");
      }
      label_log = io::OpenSurvey(options.scan_labels, ScanLabelLogInput(context.config->input));
      labeller = odometry::LabelsFromLog(*label_log);
    }
    Progress progress("odometry", expected_scans, "scans");
    const odometry::OdometryResult r =
        odometry::RunOdometry(*reader, options, IsometryFromXyzQxyzw(context.config->input.imu_from_lidar_xyz_qxyzw),
                              [&](size_t /*done*/) { progress.Advance(); }, labeller, context.out_dir);
    progress.Finish();
    const auto write_start = std::chrono::steady_clock::now();

    io::WriteTum(context.OutputPath("trajectory.tum"), r.trajectory);
    std::vector<io::StampedPose> keyframes;
    for (const auto& k : r.keyframes) keyframes.push_back({k.stamp_ns, k.world_from_body});
    io::WriteTum(context.OutputPath("keyframes.tum"), keyframes);
    // The map as PCD, and the same for LAS tools (gps_time as LAS GPS time,
    // seconds on the log's clock; scan_index and ring as extra bytes), side
    // by side: each is a serial pass over the map (~0.1 s for 2M points).
    tbb::parallel_invoke([&] { io::WritePointCloud(context.OutputPath("map.pcd"), r.map); },
                         [&] { io::WriteLas(context.OutputPath("map.las"), r.map); });
    WriteDiagnostics(context.OutputPath("diagnostics.csv"), r.diagnostics);
    WriteLoops(context.OutputPath("loops.csv"), r);
    const nlohmann::json georeference = GeoreferenceJson(r, reader->Summary().gnss_topic);
    WriteFileAtomic(context.OutputPath("georeference.json"), georeference.dump(2) + "\n");
    const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();

    std::vector<double> ms;
    double min_degeneracy = 0, inliers = 0;
    bool first = true;
    for (const auto& d : r.diagnostics) {
      ms.push_back(d.time_ms);
      inliers += static_cast<double>(d.inliers);
      if (d.iterations > 0 && (first || d.degeneracy < min_degeneracy)) {
        min_degeneracy = d.degeneracy;
        first = false;
      }
    }
    StageResult result;
    result.metrics = {{"scans", r.trajectory.size()},
                      {"scans_before_init", r.scans_before_init},
                      {"keyframes", r.keyframes.size()},
                      {"distance_m", r.distance_m},
                      {"map_points", r.map.size()},
                      {"registration_map_points", r.diagnostics.empty() ? size_t{0} : r.diagnostics.back().map_points},
                      {"registration_map_refused_points", r.map_budget_refused},
                      {"map_rarely_hit_voxels_dropped", r.map_rarely_hit_dropped},
                      {"map_refused_points", r.map_refused},
                      {"scans_labelled", r.scans_labelled},
                      {"scans_unlabelled", r.scans_unlabelled},
                      {"scans_labels_transferred", r.scans_labels_transferred},
                      {"foliage_points_not_registered", r.foliage_points_not_registered},
                      {"ms_per_scan_median", Percentile(ms, 0.5)},
                      {"ms_per_scan_p95", Percentile(ms, 0.95)},
                      {"ms_per_scan_max", ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())},
                      {"mean_inliers", ms.empty() ? 0.0 : inliers / static_cast<double>(ms.size())},
                      {"min_degeneracy", min_degeneracy},
                      {"gravity_m_s2", r.init.gravity_m_s2},
                      {"lidar_only", r.lidar_only},
                      {"loop_candidates", r.loops.size()},
                      {"loops_closed", r.loops_closed},
                      {"max_loop_correction_m", r.max_loop_correction_m},
                      {"keyframe_clouds_mb", static_cast<double>(r.keyframe_cloud_bytes) / (1 << 20)},
                      {"keyframe_clouds_spilled", r.keyframe_clouds_spilled},
                      {"longest_imu_gap_s", r.longest_imu_gap_s},
                      {"front_end_s", r.front_end_s},
                      {"time_offset_check_s", r.time_offset_check_s},
                      {"back_end_s", r.back_end_s},
                      {"write_s", write_s},
                      {"gnss_fixes", r.gnss.fixes},
                      {"georeferenced", r.georeference.valid}};
    if (r.georeference.valid) {
      result.metrics["gnss_residual_rms_horizontal_m"] = r.georeference.rms_horizontal_m;
      result.metrics["gnss_outliers"] = r.georeference.outliers;
    }
    if (r.time_offset.valid) result.metrics["time_offset_estimate_s"] = r.time_offset.offset_s;
    if (!network_ms.empty()) result.metrics["network_ms_per_scan_median"] = Percentile(network_ms, 0.5);
    for (const auto& w : r.warnings) result.warnings.push_back(w);
    if (r.scans_before_init > 0) {
      result.warnings.push_back(fmt::format("{} scans before the first IMU sample were skipped", r.scans_before_init));
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeOdometryStage() { return std::make_unique<OdometryStage>(); }

}  // namespace forestinv::pipeline
