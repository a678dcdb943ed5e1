#include "forestinv/pipeline/stages/segment_stage.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/las_classes.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"

namespace forestinv::pipeline {
namespace {

// Fields the later stages write: a copy coming with the input (a truth map's
// tree_id, another tool's heights) would be mistaken for theirs.
constexpr const char* kPipelineFields[] = {kHeightField, kTreeIdField};

// The cloud's own labels as SemanticClass values, or empty when it has none
// worth using: a `label` field (checked to hold class values), or LAS
// classification codes that include trunks (ground-only classifications from
// other software leave the trunks to find).
std::vector<uint8_t> LabelsInCloud(const PointCloud& cloud, const std::string& path, std::string* source) {
  std::vector<uint8_t> labels;
  if (const PointField* label = cloud.FindField(kLabelField)) {
    labels.resize(cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      const double v = label->values[i];
      if (!(v >= 0 && v < kNumSemanticClasses) || v != std::floor(v)) {
        throw Error(path + ": label " + std::to_string(v) + " of point " + std::to_string(i) +
                    " is not a forestinv class (0 unlabelled, 1 ground, 2 trunk, 3 foliage, 4 other)");
      }
      labels[i] = static_cast<uint8_t>(v);
    }
    *source = "label field";
    return labels;
  }
  if (const PointField* cls = cloud.FindField("classification")) {
    labels.resize(cloud.size());
    bool trunk = false;
    for (size_t i = 0; i < cloud.size(); ++i) {
      const auto c = io::SemanticFromLasClass(static_cast<uint8_t>(cls->values[i]));
      trunk = trunk || c == SemanticClass::kTrunk;
      labels[i] = static_cast<uint8_t>(c);
    }
    if (trunk) {
      *source = "LAS classification";
      return labels;
    }
  }
  return {};
}

class SegmentStage : public Stage {
 public:
  std::string_view Name() const override { return "segment"; }
  std::string_view Description() const override {
    return "Label every map point ground, trunk, foliage or other (the map's own labels or the geometric segmenter)";
  }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {kLogInput}; }
  std::vector<std::string> Outputs() const override { return {"segment/map.pcd"}; }
  nlohmann::json Params(const config::Config& config) const override {
    return {{"segment", config.ToJson()["segment"]}};
  }
  int Version() const override { return 1; }

  StageResult Run(const StageContext& context) const override {
    const std::string& path = context.log_path;
    if (context.input_kind != InputKind::kMap) {
      throw Error(path + ": segmenting a survey log needs the odometry stage's map, and this build has no "
                         "odometry yet; give a point-cloud map (LAS/PCD/PLY) instead");
    }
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

    std::string source;
    std::vector<uint8_t> labels;
    if (options.method != "geometric") labels = LabelsInCloud(map, path, &source);
    if (labels.empty() && options.method == "labels") {
      throw Error(path + ": segment.method is labels but the cloud has no label field and no LAS "
                         "classification with trunks (code 64); use segment.method=auto or geometric");
    }
    StageResult result;
    if (labels.empty()) {
      segment::SegmentStats stats;
      labels = segment::SegmentGeometric(map, options, &stats);
      source = "geometric segmenter";
      result.metrics["geometric_s"] = stats.elapsed_s;
    }
    map.RemoveField("classification");
    std::vector<double>& field = map.AddField(kLabelField, FieldType::kUInt8);
    for (size_t i = 0; i < map.size(); ++i) field[i] = labels[i];
    WriteStageMap(context.OutputPath("map.pcd"), map);

    result.metrics["points"] = map.size();
    result.metrics["dropped_non_finite"] = dropped;
    result.metrics["labels_from"] = source;
    result.metrics["classes"] = ClassCounts(map);
    if (dropped > 0) result.warnings.push_back(std::to_string(dropped) + " points without finite coordinates dropped");
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeSegmentStage() { return std::make_unique<SegmentStage>(); }

}  // namespace forestinv::pipeline
