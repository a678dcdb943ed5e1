#pragma once
// The one interface every survey-log reader implements (ROS 1 bags, scan
// folders; ROS 2 bags later). Messages stream in time order without loading
// the whole log; Summary() describes the log for `forestinv info`.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/config/input_options.hpp"
#include "forestinv/core/log_messages.hpp"

namespace forestinv::io {

struct TopicSummary {
  std::string name;
  std::string type;        // "sensor_msgs/PointCloud2"
  uint64_t message_count = 0;
  int64_t first_stamp_ns = 0;  // receive-time stamps of the first and last message
  int64_t last_stamp_ns = 0;
  double RateHz() const {
    return message_count > 1 && last_stamp_ns > first_stamp_ns
               ? (message_count - 1) * 1e9 / double(last_stamp_ns - first_stamp_ns)
               : 0.0;
  }
};

struct FieldSummary {
  std::string name;
  std::string type;  // "float32", "uint16", ...
};

struct LogSummary {
  std::string path;
  std::string format;       // "ROS1 bag v2.0", "scan folder (KITTI .bin)"
  std::string compression;  // "bz2", "lz4", "none", "mixed: bz2, none"
  uint64_t size_bytes = 0;
  int64_t start_ns = 0, end_ns = 0;
  std::vector<TopicSummary> topics;
  // Topics `run` would use ("" when none).
  std::string lidar_topic, imu_topic, gnss_topic;
  // From the first scan: its fields and the per-point time convention found,
  // e.g. "ouster: field t uint32, nanoseconds relative to the header stamp".
  std::vector<FieldSummary> point_fields;
  std::string point_time_convention;
  // From the IMU at the start: "m/s2" or "g", and the gravity magnitude seen.
  std::string imu_accel_unit;
  double imu_gravity_norm = 0;
  std::vector<std::string> warnings;  // things a user should know (shown by info)
  double DurationS() const { return (end_ns - start_ns) * 1e-9; }
};

struct LogMessage {
  enum class Kind { kScan, kImu, kGnss };
  Kind kind = Kind::kScan;
  int64_t stamp_ns = 0;  // on the IMU clock (LiDAR stamps shifted by lidar_time_offset_s)
  Scan scan;
  ImuSample imu;
  GnssFix gnss;
};

struct ReadStats {
  uint64_t scans = 0, imu_samples = 0, gnss_fixes = 0;
  uint64_t dropped_invalid_points = 0;  // NaN / inf, dropped and counted
  uint64_t dropped_near_points = 0;     // closer than min_range_m
  uint64_t skipped_empty_scans = 0;
  uint64_t duplicate_messages = 0;      // same topic and header stamp as the one before: dropped
  bool truncated = false;               // read stopped at a truncation (allow_truncated)
  std::string truncation;               // how far it read, for the log
};

class SurveyReader {
 public:
  virtual ~SurveyReader() = default;
  virtual const LogSummary& Summary() const = 0;
  // Next message in time order; false at the end. Throws Error naming the file
  // and problem (timestamps going backwards, an IMU gap, an empty scan, ...).
  virtual bool Next(LogMessage* message) = 0;
  virtual const ReadStats& Stats() const = 0;
};

// Opens a ROS 1 bag (.bag) or a scan folder, choosing by content, not only by
// name. Throws Error naming the path when it is missing or not a survey log.
std::unique_ptr<SurveyReader> OpenSurvey(const std::string& path,
                                         const config::InputOptions& options);

}  // namespace forestinv::io
