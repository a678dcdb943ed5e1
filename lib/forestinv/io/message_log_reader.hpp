#pragma once
// Internal to the bag readers (rosbag_reader.cpp, ros2_reader.cpp): what a
// ROS 1 and a ROS 2 bag reader share once messages are bytes — choosing the
// LiDAR, IMU and GNSS topics, inspecting the first scan (fields, per-point
// time) and the first seconds of IMU (accelerometer unit), the clock check,
// per-topic order and IMU-gap checks, and the reorder window that releases
// messages in header-stamp order. What differs is a BagCodec: the type names
// and the parsers of one serialization.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "forestinv/config/input_options.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/rosbag_backend.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

// A message whose bytes do not parse; what() is the reason without the place,
// which the reader adds (file, topic, message number, time into the bag).
class BadMessage : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BagCodec {
  std::string point_cloud2_type, imu_type, nav_sat_fix_type;  // "sensor_msgs/PointCloud2", ...
  // Parsers; they throw BadMessage for bytes that do not parse.
  std::function<RawPointCloud2(const RawBagMessage&)> point_cloud2;
  std::function<ImuSample(const RawBagMessage&)> imu;
  std::function<GnssFix(const RawBagMessage&)> nav_sat_fix;
  // Why a topic of a known type cannot be decoded ("serialized as json, not
  // cdr"), or "" when it can. May be empty: every topic can.
  std::function<std::string(const std::string& topic)> undecodable;
};

// `seed` holds what the opener knows: path, format, size_bytes and the
// warnings so far; topics, compressions and the time span come from the
// backend. A non-empty `truncation` marks the read as cut short (ReadStats).
std::unique_ptr<SurveyReader> MakeMessageLogReader(const config::InputOptions& options,
                                                   std::unique_ptr<BagBackend> backend, BagCodec codec,
                                                   LogSummary seed, const std::string& truncation);

}  // namespace forestinv::io
