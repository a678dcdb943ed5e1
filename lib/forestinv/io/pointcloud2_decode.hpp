#pragma once
// Decoding of a sensor_msgs/PointCloud2 layout into a Scan, without ROS types:
// the ROS 1 bag reader fills a RawPointCloud2 from its serialized message and a
// ROS 2 (CDR) reader can do the same. Per-point time is found by field name and
// its unit and reference (relative to the header stamp, or absolute) are
// detected from the values, because drivers disagree with their own names.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "forestinv/core/log_messages.hpp"

namespace forestinv::io {

// sensor_msgs/PointField datatype codes.
enum PointFieldCode : uint8_t {
  kPfInt8 = 1,
  kPfUInt8 = 2,
  kPfInt16 = 3,
  kPfUInt16 = 4,
  kPfInt32 = 5,
  kPfUInt32 = 6,
  kPfFloat32 = 7,
  kPfFloat64 = 8,
};

struct RawPointField {
  std::string name;
  uint32_t offset = 0;   // bytes from the start of a point
  uint8_t datatype = 0;  // PointFieldCode
  uint32_t count = 1;    // elements; only the first is decoded
};

// The PointCloud2 layout. `data` is not owned: it points into the message buffer.
struct RawPointCloud2 {
  int64_t stamp_ns = 0;  // header stamp
  std::string frame_id;
  uint32_t height = 0, width = 0;
  std::vector<RawPointField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0, row_step = 0;
  const uint8_t* data = nullptr;
  size_t data_size = 0;
};

// How per-point time was stored and how it was read.
struct PointTimeLayout {
  bool present = false;         // false: no usable per-point time
  std::string convention;       // "velodyne", "ouster", "livox", "hesai" ("none" when absent)
  std::string field;            // "t"
  uint8_t datatype = 0;         // PointFieldCode of the field
  double seconds_per_unit = 1;  // 1 (s), 1e-3, 1e-6 or 1e-9 (ns)
  // kRelative: offsets from the header stamp; kAbsolute: same clock as the
  // header stamp; kSensorClock: absolute on another clock, so offsets are taken
  // from the earliest point of each sweep.
  enum class Reference { kRelative, kAbsolute, kSensorClock } reference = Reference::kRelative;
  // "ouster: field t uint32, nanoseconds relative to the header stamp"
  std::string description;
  // Set when values contradict a forced convention or needed a fallback.
  std::string warning;
};

struct PointCloud2DecodeOptions {
  // "auto", "none", "velodyne", "ouster", "livox" or "hesai" (input.point_time).
  std::string point_time = "auto";
  double min_range_m = 0.0;  // points closer than this are dropped and counted
  // The layout found on an earlier scan of the same topic: reused so that every
  // scan is read the same way (a sweep with constant time cannot flip the unit).
  std::optional<PointTimeLayout> time_layout;
  // A cloud of more points is refused before it is decoded (input.max_points_per_scan); 0: no limit.
  uint64_t max_points = 0;
};

struct PointCloud2DecodeResult {
  Scan scan;  // scan.dropped_invalid counts NaN / inf points
  PointTimeLayout time;
  size_t dropped_near = 0;  // closer than min_range_m
};

// "float32", "uint16", ...; "?" for an unknown code.
const char* PointFieldCodeName(uint8_t datatype);

// Decodes x, y, z (any numeric type), intensity, reflectivity, ring (or Livox
// line), Livox tag and per-point time into fields::kTimeOffsetNs relative to the
// header stamp. Throws Error prefixed with `where` (file, topic, message) when
// x/y/z are missing, the layout does not fit the data, or a forced point_time
// field is absent.
PointCloud2DecodeResult DecodePointCloud2(const RawPointCloud2& cloud,
                                          const PointCloud2DecodeOptions& options, const std::string& where);

}  // namespace forestinv::io
