#include "forestinv/pipeline/stages/segment_stage.hpp"

#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/core/hashing.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/network_labels.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/segment/map_labels.hpp"
#include "forestinv/segment/network_refinement.hpp"

namespace forestinv::pipeline {
namespace {

// Fields the later stages write: a copy coming with the input (a truth map's
// tree_id, another tool's heights) would be mistaken for theirs.
constexpr const char* kPipelineFields[] = {kHeightField, kTreeIdField};
constexpr const char* kOdometryMap = "odometry/map.pcd";
constexpr const char* kTrajectory = "odometry/trajectory.tum";

// The models a run could load, by content: a retrained model reruns the stage.
nlohmann::json ModelFingerprints(const config::SegmentOptions& options) {
  nlohmann::json out = nlohmann::json::object();
  auto add = [&](const std::filesystem::path& p) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) return;
    const Fingerprint f = FingerprintPath(p.string());
    out[p.filename().string()] = f.head_tail_hash;
  };
  if (!options.model.empty()) {
    add(options.model);
    return out;
  }
  for (const std::string& dir : ModelDirs()) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      if (e.path().extension() == ".pt" && !out.contains(e.path().filename().string())) add(e.path());
    }
  }
  return out;
}

class SegmentStage : public Stage {
 public:
  std::string_view Name() const override { return "segment"; }
  std::string_view Description() const override {
    return "Label every map point ground, trunk, foliage or other (range-image network on the scans, the map's own labels, or the geometric segmenter)";
  }
  std::vector<std::string> Inputs(InputKind kind) const override {
    if (kind == InputKind::kMap) return {kLogInput};
    return {kLogInput, kOdometryMap, kTrajectory};
  }
  std::vector<std::string> Outputs() const override { return {"segment/map.pcd"}; }
  nlohmann::json Params(const config::Config& config) const override {
    nlohmann::json params = {{"segment", config.ToJson()["segment"]}};
    if (config.segment.method == "network") {
      params["models"] = ModelFingerprints(config.segment);
    }
    return params;
  }
  // 2: the range-image network on survey logs; 3: stems tracked into the crown;
  // 4: logs and rocks found as bumps over the ground
  int Version() const override { return 4; }

  StageResult Run(const StageContext& context) const override {
    // A survey log's map is the odometry's, labelled by the geometric
    // segmenter or (method network) through its scans by the network; a map
    // input keeps its own labels or gets the geometric segmenter's.
    const std::string path =
        context.input_kind == InputKind::kMap ? context.log_path : context.InputPath(kOdometryMap);
    const config::SegmentOptions& options = context.config->segment;
    PointCloud map = io::ReadPointCloud(path);
    for (const char* f : kPipelineFields) map.RemoveField(f);
    // Points without coordinates carry nothing a later stage could use.
    std::vector<bool> finite(map.size());
    size_t dropped = 0;
    for (size_t i = 0; i < map.size(); ++i) {
      finite[i] = map.xyz[i].allFinite();
      dropped += finite[i] ? 0 : 1;
    }
    if (dropped > 0) map.Filter(finite);
    if (map.empty()) throw Error(path + ": no points with finite coordinates");

    StageResult result;
    std::vector<uint8_t> labels;
    if (context.input_kind == InputKind::kSurveyLog && options.method == "network") {
      const ModelChoice model = FindSegmentationModel(*context.config, context.log_path);
      if (model.path.empty()) throw Error("segment.method = network: " + model.why);
      const auto trajectory = io::ReadTum(context.InputPath(kTrajectory));
      std::string scans_dir;
      if (options.write_scan_labels) {
        scans_dir = context.OutputPath("scans");
        std::filesystem::create_directories(scans_dir);
      }
      NetworkLabels n = LabelMapWithNetwork(map, context.log_path, trajectory, *context.config, model,
                                            context.threads, scans_dir);
      labels = std::move(n.labels);
      const segment::NetworkRefinementStats refined = segment::RefineWithGeometry(map, options, &labels);
      result.metrics["labels_from"] = "range-image network";
      result.metrics["network"] = n.metrics;
      result.metrics["network"]["trunk_not_confirmed"] = refined.trunk_not_confirmed;
      result.metrics["stems_tracked"] = refined.tracking.stems;
      result.metrics["stem_tracking_points"] = refined.tracking.points_relabelled;
      result.metrics["debris_pieces"] = refined.debris.pieces_kept;
      result.metrics["debris_points"] = refined.debris.points_relabelled;
      result.metrics["debris_s"] = refined.debris.elapsed_s;
      result.metrics["refinement_s"] = refined.elapsed_s;
      for (auto& w : n.warnings) result.warnings.push_back(std::move(w));
    }
    if (labels.empty()) {
      segment::MapLabels labelled;
      try {
        labelled = segment::LabelMap(map, options);
      } catch (const Error& e) {
        throw Error(path + ": " + e.what());  // which file's labels were wrong
      }
      labels = std::move(labelled.labels);
      result.metrics["labels_from"] = labelled.method == "geometric" ? std::string("geometric segmenter")
                                                                     : segment::LabelSourceName(labelled.source);
      if (labelled.method == "geometric") {
        result.metrics["geometric_s"] = labelled.stats.elapsed_s;
        result.metrics["stems_tracked"] = labelled.stats.tracked_stems;
        result.metrics["stem_tracking_points"] = labelled.stats.tracked_points;
        result.metrics["stem_tracking_s"] = labelled.stats.tracking_s;
        result.metrics["debris_pieces"] = labelled.stats.debris_pieces;
        result.metrics["debris_points"] = labelled.stats.debris_points;
        result.metrics["debris_s"] = labelled.stats.debris_s;
      }
    }
    map.RemoveField("classification");
    std::vector<double>& field = map.AddField(kLabelField, FieldType::kUInt8);
    for (size_t i = 0; i < map.size(); ++i) field[i] = labels[i];
    WriteStageMap(context.OutputPath("map.pcd"), map);

    result.metrics["points"] = map.size();
    result.metrics["dropped_non_finite"] = dropped;
    result.metrics["classes"] = ClassCounts(map);
    if (dropped > 0) result.warnings.push_back(std::to_string(dropped) + " points without finite coordinates dropped");
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeSegmentStage() { return std::make_unique<SegmentStage>(); }

}  // namespace forestinv::pipeline
