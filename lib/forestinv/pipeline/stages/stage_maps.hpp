#pragma once
// The labelled map handed from stage to stage (segment → normalize-dem →
// cluster → report): a binary PCD with x, y, z (double when georeferenced),
// the source's own fields (intensity, time, ring, ...) and the fields the
// stages add — label (uint8 SemanticClass), height_m (float32, NaN where the
// DEM has no data), tree_id (int32, 0 = no tree).
#include <nlohmann/json.hpp>
#include <string>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

inline constexpr const char* kLabelField = "label";
inline constexpr const char* kHeightField = "height_m";
inline constexpr const char* kTreeIdField = "tree_id";

// Reads a stage map and checks that it has `required_field` (unless empty);
// Error names the file and the stage that should have written the field.
PointCloud ReadStageMap(const std::string& path, const std::string& required_field = "");

void WriteStageMap(const std::string& path, const PointCloud& map);

// {"ground": n, "trunk": n, ...} from the label field (every class, zeros included).
nlohmann::json ClassCounts(const PointCloud& map);

// The coordinate system of the run's input as OGC WKT: a LAS map's own
// (las.hpp LasHeader::crs_wkt); empty for other inputs (survey logs are mapped
// in the frame of their first scan).
std::string InputCrsWkt(const StageContext& context);

}  // namespace forestinv::pipeline
