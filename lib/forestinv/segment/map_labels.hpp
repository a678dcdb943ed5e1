#pragma once
// Labels for a point-cloud map, by segment.method: the labels the cloud
// already carries (a `label` field of SemanticClass values, or a LAS
// `classification` with trunks in it) or the geometric segmenter.
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"

namespace forestinv::segment {

enum class LabelSource : uint8_t {
  kNone,            // no usable labels in the cloud
  kLabelField,      // a `label` field: SemanticClass values
  kClassification,  // a LAS `classification` field with trunks (code 64) in it
};
const char* LabelSourceName(LabelSource source);

// What labels the cloud carries. A LAS classification counts only when it
// holds trunks (code 64, io/las_classes.hpp): every LAS file has the field,
// and one from other software that marks ground and vegetation but no stems
// leaves the inventory nothing to measure, so the geometric segmenter runs.
LabelSource FindLabelSource(const PointCloud& cloud);

// The cloud's own labels as SemanticClass values. From a `label` field, values
// outside 0..4 are an Error; from a LAS classification, codes map as in
// io/las_classes.hpp (2 ground; 3, 4, 5 foliage; 64 trunk; 0, 1 unlabelled;
// any other code other). Throws Error when the source is kNone.
std::vector<uint8_t> LabelsFromCloud(const PointCloud& cloud, LabelSource source);

struct MapLabels {
  std::vector<uint8_t> labels;  // one SemanticClass value per point
  std::string method;           // "geometric" or "labels": what was done
  LabelSource source = LabelSource::kNone;  // where "labels" came from
  SegmentStats stats;           // the geometric segmenter's, when it ran
};

// Labels every point of `map` by options.method ("auto", "geometric",
// "labels"); "labels" on a cloud without labels is an Error that says so.
MapLabels LabelMap(const PointCloud& map, const config::SegmentOptions& options);

}  // namespace forestinv::segment
