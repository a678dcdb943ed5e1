#include "forestinv/io/log_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>

namespace forestinv::io {
namespace {

std::string OrNone(const std::string& s) { return s.empty() ? "(none)" : s; }

std::string FormatSize(uint64_t bytes) {
  if (bytes >= (1ull << 30)) return fmt::format("{:.2f} GiB", bytes / double(1ull << 30));
  if (bytes >= (1ull << 20)) return fmt::format("{:.1f} MiB", bytes / double(1ull << 20));
  if (bytes >= (1ull << 10)) return fmt::format("{:.1f} KiB", bytes / double(1ull << 10));
  return fmt::format("{} B", bytes);
}

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = -min;
};

Bounds ComputeBounds(const PointCloud& cloud) {
  Bounds b;
  for (const auto& p : cloud.xyz) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

}  // namespace

std::string FormatLogSummary(const LogSummary& s) {
  std::string out;
  out += fmt::format("path:        {}\n", s.path);
  out += fmt::format("format:      {}\n", s.format);
  out += fmt::format("size:        {}\n", FormatSize(s.size_bytes));
  if (!s.compression.empty()) out += fmt::format("compression: {}\n", s.compression);
  out += fmt::format("duration:    {:.1f} s\n", s.DurationS());
  out += "topics:\n";
  size_t width = 5;
  for (const auto& t : s.topics) width = std::max(width, t.name.size());
  for (const auto& t : s.topics) {
    out += fmt::format("  {:<{}}  {:<28} {:>8} msgs  {:>7.1f} Hz\n", t.name, width, t.type,
                       t.message_count, t.RateHz());
  }
  out += "run would use:\n";
  out += fmt::format("  lidar: {}\n  imu:   {}\n  gnss:  {}\n", OrNone(s.lidar_topic),
                     OrNone(s.imu_topic), OrNone(s.gnss_topic));
  if (!s.point_fields.empty()) {
    out += "point fields:";
    for (const auto& f : s.point_fields) out += fmt::format(" {}:{}", f.name, f.type);
    out += "\n";
  }
  if (!s.point_time_convention.empty()) out += fmt::format("point time:  {}\n", s.point_time_convention);
  if (!s.imu_accel_unit.empty()) {
    out += fmt::format("imu accel:   {} (gravity norm at rest {:.3f})\n", s.imu_accel_unit,
                       s.imu_gravity_norm);
  }
  for (const auto& w : s.warnings) out += "warning: " + w + "\n";
  return out;
}

nlohmann::json LogSummaryToJson(const LogSummary& s) {
  nlohmann::json j;
  j["path"] = s.path;
  j["format"] = s.format;
  j["size_bytes"] = s.size_bytes;
  j["compression"] = s.compression;
  j["start_ns"] = s.start_ns;
  j["end_ns"] = s.end_ns;
  j["duration_s"] = s.DurationS();
  j["topics"] = nlohmann::json::array();
  for (const auto& t : s.topics) {
    j["topics"].push_back({{"name", t.name},
                           {"type", t.type},
                           {"messages", t.message_count},
                           {"rate_hz", t.RateHz()}});
  }
  j["lidar_topic"] = s.lidar_topic;
  j["imu_topic"] = s.imu_topic;
  j["gnss_topic"] = s.gnss_topic;
  j["point_fields"] = nlohmann::json::array();
  for (const auto& f : s.point_fields) j["point_fields"].push_back({{"name", f.name}, {"type", f.type}});
  j["point_time_convention"] = s.point_time_convention;
  j["imu_accel_unit"] = s.imu_accel_unit;
  j["imu_gravity_norm"] = s.imu_gravity_norm;
  j["warnings"] = s.warnings;
  return j;
}

std::string FormatCloudSummary(const std::string& path, const PointCloud& cloud) {
  const Bounds b = ComputeBounds(cloud);
  std::string out;
  out += fmt::format("path:    {}\n", path);
  out += fmt::format("format:  point-cloud map\npoints:  {}\n", cloud.size());
  if (!cloud.empty()) {
    out += fmt::format("bounds:  x {:.3f} … {:.3f}  y {:.3f} … {:.3f}  z {:.3f} … {:.3f} m\n", b.min.x(),
                       b.max.x(), b.min.y(), b.max.y(), b.min.z(), b.max.z());
  }
  out += "fields: ";
  for (const auto& f : cloud.fields()) out += fmt::format(" {}:{}", f.name, FieldTypeName(f.type));
  out += "\n";
  if (const PointField* cls = cloud.FindField("classification")) {
    std::map<int, size_t> counts;
    for (double v : cls->values) ++counts[static_cast<int>(v)];
    out += "classes:";
    for (const auto& [c, n] : counts) out += fmt::format(" {}:{}", c, n);
    out += "\n";
  }
  return out;
}

nlohmann::json CloudSummaryToJson(const std::string& path, const PointCloud& cloud) {
  const Bounds b = ComputeBounds(cloud);
  nlohmann::json j;
  j["path"] = path;
  j["format"] = "point-cloud map";
  j["points"] = cloud.size();
  if (!cloud.empty()) {
    j["bounds_min"] = {b.min.x(), b.min.y(), b.min.z()};
    j["bounds_max"] = {b.max.x(), b.max.y(), b.max.z()};
  }
  j["fields"] = nlohmann::json::array();
  for (const auto& f : cloud.fields()) j["fields"].push_back({{"name", f.name}, {"type", FieldTypeName(f.type)}});
  return j;
}

}  // namespace forestinv::io
