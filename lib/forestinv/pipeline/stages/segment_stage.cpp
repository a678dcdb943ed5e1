#include "forestinv/pipeline/stages/segment_stage.hpp"

#include "forestinv/core/error.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/segment/map_labels.hpp"

namespace forestinv::pipeline {
namespace {

// Fields the later stages write: a copy coming with the input (a truth map's
// tree_id, another tool's heights) would be mistaken for theirs.
constexpr const char* kPipelineFields[] = {kHeightField, kTreeIdField};
constexpr const char* kOdometryMap = "odometry/map.pcd";

class SegmentStage : public Stage {
 public:
  std::string_view Name() const override { return "segment"; }
  std::string_view Description() const override {
    return "Label every map point ground, trunk, foliage or other (the map's own labels or the geometric segmenter)";
  }
  std::vector<std::string> Inputs(InputKind kind) const override {
    if (kind == InputKind::kMap) return {kLogInput};
    return {kOdometryMap};
  }
  std::vector<std::string> Outputs() const override { return {"segment/map.pcd"}; }
  nlohmann::json Params(const config::Config& config) const override {
    return {{"segment", config.ToJson()["segment"]}};
  }
  int Version() const override { return 1; }

  StageResult Run(const StageContext& context) const override {
    // A survey log's map is the odometry's (unlabelled until the range-image
    // network lands: segment.method auto runs the geometric segmenter on it).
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

    segment::MapLabels labelled;
    try {
      labelled = segment::LabelMap(map, options);
    } catch (const Error& e) {
      throw Error(path + ": " + e.what());  // which file's labels were wrong
    }
    const std::vector<uint8_t>& labels = labelled.labels;
    StageResult result;
    result.metrics["labels_from"] = labelled.method == "geometric" ? std::string("geometric segmenter")
                                                                   : segment::LabelSourceName(labelled.source);
    if (labelled.method == "geometric") result.metrics["geometric_s"] = labelled.stats.elapsed_s;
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
