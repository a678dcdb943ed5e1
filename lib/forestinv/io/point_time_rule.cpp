#include "forestinv/io/point_time_rule.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/core/log_messages.hpp"

namespace forestinv::io {
namespace {

// Absolute per-point times further than this from the scan stamp are on
// another clock than the stamps file: offsets then count from the sweep's first point.
constexpr int64_t kMaxAbsoluteSkewNs = 1'000'000'000;

}  // namespace

PointTimeRule ChoosePointTime(const PointCloud& cloud, const std::string& option, int64_t stamp_ns,
                              const std::string& file) {
  PointTimeRule rule;
  if (option == "none") {
    rule.description = "none (input.point_time = none)";
    return rule;
  }
  struct Candidate {
    const char* convention;
    const char* field;
    double ns_per_unit;  // 0: absolute, unit by magnitude
    bool absolute;
  };
  static const Candidate kCandidates[] = {
      {"auto", fields::kTimeOffsetNs, 1, false}, {"velodyne", "time", 1e9, false},
      {"ouster", "t", 1, false},                 {"hesai", "timestamp", 1e9, true},
      {"livox", "timestamp", 1, true},           {"auto", "timestamp", 0, true}};
  for (const Candidate& c : kCandidates) {
    const bool applies = option == "auto" ? std::strcmp(c.field, "timestamp") != 0 || c.ns_per_unit == 0
                                          : option == c.convention;
    if (!applies) continue;
    const PointField* f = cloud.FindField(c.field);
    if (f == nullptr) {
      if (option == "auto") continue;
      std::string names;
      for (const PointField& g : cloud.fields()) names += (names.empty() ? "" : ", ") + g.name;
      throw Error(file + ": input.point_time = " + option + " needs field '" + c.field +
                  "', which the scan lacks (fields: " + (names.empty() ? "none" : names) + ")");
    }
    rule.field = c.field;
    rule.absolute = c.absolute;
    rule.ns_per_unit = c.ns_per_unit;
    double lo = f->values.empty() ? 0 : *std::min_element(f->values.begin(), f->values.end());
    if (c.ns_per_unit == 0) rule.ns_per_unit = std::abs(lo) > 1e12 ? 1 : 1e9;
    const std::string unit = rule.ns_per_unit == 1 ? "nanoseconds" : "seconds";
    rule.description = "field " + rule.field + " " + FieldTypeName(f->type) + ", " + unit +
                       (rule.absolute ? " (absolute)" : " relative to the scan stamp");
    if (rule.absolute && std::abs(lo * rule.ns_per_unit - double(stamp_ns)) > kMaxAbsoluteSkewNs) {
      rule.from_first_point = true;
      rule.description += ", on another clock than the stamps: offsets from each sweep's first point";
    }
    return rule;
  }
  rule.description = "none (no time_offset_ns, time, t or timestamp field)";
  return rule;
}

void ApplyPointTime(const PointTimeRule& rule, int64_t stamp_ns, const std::string& file, PointCloud* cloud) {
  const PointField* f = cloud->FindField(rule.field);
  if (f == nullptr) throw Error(file + ": no field '" + rule.field + "', which the first scan had");
  std::vector<double> offsets = f->values;
  double origin = 0;
  if (rule.absolute) {
    origin = rule.from_first_point && !offsets.empty() ? *std::min_element(offsets.begin(), offsets.end()) * rule.ns_per_unit
                                                       : double(stamp_ns);
  }
  for (double& v : offsets) v = v * rule.ns_per_unit - origin;
  if (rule.field != fields::kTimeOffsetNs) cloud->RemoveField(rule.field);
  cloud->AddField(fields::kTimeOffsetNs, FieldType::kFloat64) = std::move(offsets);
}

}  // namespace forestinv::io
