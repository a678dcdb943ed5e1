#pragma once
// Human-readable and JSON renderings of what a log or map holds (`forestinv info`).
#include <nlohmann/json.hpp>
#include <string>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

std::string FormatLogSummary(const LogSummary& summary);
nlohmann::json LogSummaryToJson(const LogSummary& summary);

// For a point-cloud map: point count, bounds and fields.
std::string FormatCloudSummary(const std::string& path, const PointCloud& cloud);
nlohmann::json CloudSummaryToJson(const std::string& path, const PointCloud& cloud);

}  // namespace forestinv::io
