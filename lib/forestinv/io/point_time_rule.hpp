#pragma once
// Per-point time in a scan folder's PCD/PLY scans (see scan_folder.hpp):
// which field holds it and in which unit and reference, decided on the first
// scan and applied to every scan as fields::kTimeOffsetNs.
#include <cstdint>
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv::io {

// How per-point time is read from the scans: decided on the first scan, kept for all.
struct PointTimeRule {
  std::string field;        // source field; empty when there is no per-point time
  double ns_per_unit = 1;   // 1e9 for seconds
  bool absolute = false;    // values on a clock rather than offsets from the stamp
  bool from_first_point = false;  // absolute, but on another clock than the stamps file
  std::string description;
};

// The rule for input.point_time `option` ("auto", "none", "velodyne",
// "ouster", "hesai" or "livox") on `cloud`, the first scan, stamped
// `stamp_ns`. Throws Error naming `file` when a forced convention's field is
// absent.
PointTimeRule ChoosePointTime(const PointCloud& cloud, const std::string& option, int64_t stamp_ns,
                              const std::string& file);

// Replaces the rule's field by fields::kTimeOffsetNs, nanoseconds after
// `stamp_ns`. Throws Error naming `file` when the scan lacks the field.
void ApplyPointTime(const PointTimeRule& rule, int64_t stamp_ns, const std::string& file, PointCloud* cloud);

}  // namespace forestinv::io
