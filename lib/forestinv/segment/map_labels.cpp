#include "forestinv/segment/map_labels.hpp"

#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/las_classes.hpp"

namespace forestinv::segment {

const char* LabelSourceName(LabelSource source) {
  switch (source) {
    case LabelSource::kNone: return "none";
    case LabelSource::kLabelField: return "label field";
    case LabelSource::kClassification: return "LAS classification";
  }
  return "?";
}

LabelSource FindLabelSource(const PointCloud& cloud) {
  if (cloud.HasField("label")) return LabelSource::kLabelField;
  if (const PointField* cls = cloud.FindField("classification")) {
    for (double v : cls->values) {
      if (v == io::kLasTrunk) return LabelSource::kClassification;
    }
  }
  return LabelSource::kNone;
}

std::vector<uint8_t> LabelsFromCloud(const PointCloud& cloud, LabelSource source) {
  std::vector<uint8_t> labels(cloud.size());
  if (source == LabelSource::kLabelField) {
    const std::vector<double>& values = cloud.Field("label");
    for (size_t i = 0; i < labels.size(); ++i) {
      const double v = values[i];
      if (!(v >= 0 && v < kNumSemanticClasses) || v != std::floor(v)) {
        throw Error("segment: point " + std::to_string(i) + " has label " + std::to_string(v) +
                    ", not a class 0..4 (0 unlabelled, 1 ground, 2 trunk, 3 foliage, 4 other)");
      }
      labels[i] = static_cast<uint8_t>(v);
    }
  } else if (source == LabelSource::kClassification) {
    const std::vector<double>& values = cloud.Field("classification");
    for (size_t i = 0; i < labels.size(); ++i) {
      labels[i] = static_cast<uint8_t>(io::SemanticFromLasClass(static_cast<uint8_t>(values[i])));
    }
  } else {
    throw Error("segment: the cloud carries no labels (no label field, no LAS classification with trunks, code 64)");
  }
  return labels;
}

MapLabels LabelMap(const PointCloud& map, const config::SegmentOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("segment." + why);
  if (options.method == "network") {
    throw Error(
        "segment.method = network labels the scans of a survey log, and a point-cloud map has none; "
        "use method auto, geometric or labels");
  }
  MapLabels out;
  const LabelSource source = FindLabelSource(map);
  if (options.method == "labels" || (options.method == "auto" && source != LabelSource::kNone)) {
    if (source == LabelSource::kNone) {
      throw Error(
          "segment.method = labels, but the cloud has no label field and no LAS classification with trunks (code 64); "
          "use method auto or geometric");
    }
    out.method = "labels";
    out.source = source;
    out.labels = LabelsFromCloud(map, source);
    return out;
  }
  out.method = "geometric";
  out.labels = SegmentGeometric(map, options, &out.stats);
  return out;
}

}  // namespace forestinv::segment
