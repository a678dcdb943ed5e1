#pragma once
// The ROS 2 bag reader: sensor_msgs/msg/PointCloud2, Imu and NavSatFix from
// MCAP or sqlite3 bags (ros2_bag.hpp), CDR-decoded (ros2_messages.hpp) into
// the same messages, checks and summary as the ROS 1 reader gives, so every
// stage, `forestinv info` and per-point time detection work unchanged.
#include <memory>
#include <string>

#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

// Opens a bag folder (metadata.yaml), metadata.yaml itself, or one .mcap/.db3
// file. Throws Error naming the path when it is not a readable ROS 2 bag, and
// for a cut-off MCAP unless options.allow_truncated. Like OpenRosbag, problems
// that only matter for processing (no or several PointCloud2 topics, an
// unknown IMU unit) are listed in Summary().warnings and thrown by Next().
// Topics of types forestinv cannot decode are counted in a warning.
std::unique_ptr<SurveyReader> OpenRos2Bag(const std::string& path, const config::InputOptions& options);

}  // namespace forestinv::io
