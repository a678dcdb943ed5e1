#include "forestinv/pipeline/stages/stage_maps.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/pcd.hpp"

namespace forestinv::pipeline {
namespace {

const char* ProducerOfField(const std::string& field) {
  if (field == kLabelField) return "segment";
  if (field == kHeightField) return "normalize-dem";
  if (field == kTreeIdField) return "cluster";
  return "an earlier stage";
}

}  // namespace

PointCloud ReadStageMap(const std::string& path, const std::string& required_field) {
  PointCloud map = io::ReadPcd(path);
  if (!required_field.empty() && !map.HasField(required_field)) {
    throw Error(path + ": no " + required_field + " field (written by " + ProducerOfField(required_field) +
                "; rerun it)");
  }
  return map;
}

void WriteStageMap(const std::string& path, const PointCloud& map) {
  map.CheckConsistent();
  io::WritePcd(path, map);
}

nlohmann::json ClassCounts(const PointCloud& map) {
  std::array<size_t, kNumSemanticClasses> counts{};
  if (const PointField* label = map.FindField(kLabelField)) {
    for (double v : label->values) {
      const int c = static_cast<int>(v);
      if (c >= 0 && c < kNumSemanticClasses) ++counts[c];
    }
  }
  nlohmann::json out = nlohmann::json::object();
  for (int c = 0; c < kNumSemanticClasses; ++c) {
    out[SemanticClassName(static_cast<SemanticClass>(c))] = counts[c];
  }
  return out;
}

std::string InputCrsWkt(const StageContext& context) {
  if (context.input_kind != InputKind::kMap || context.log_path.empty()) return "";
  std::string ext = std::filesystem::path(context.log_path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".las" ? io::ReadLasHeader(context.log_path).crs_wkt : "";
}

}  // namespace forestinv::pipeline
