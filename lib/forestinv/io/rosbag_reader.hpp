#pragma once
// The ROS 1 bag reader: sensor_msgs/PointCloud2, Imu and NavSatFix streamed in
// time order through rosbag_storage, or through the linear BagScanner when the
// bag's index is missing (truncated). ROS types stay inside the .cpp.
#include <memory>
#include <string>

#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

// Whether the file starts with the ROS bag v2.0 magic (false when missing).
bool IsRosbag(const std::string& path);

// Opens a bag and builds its summary (topics, compression, the first scan's
// fields and time convention, the IMU unit). Throws Error "<path>: no such
// file", "<path>: not a ROS1 bag (...)", or "<path>: truncated bag: ..." unless
// options.allow_truncated. Problems that only matter for processing (no or
// several PointCloud2 topics, an unknown IMU unit) do not throw here: they are
// listed in Summary().warnings and thrown by the first Next(), so `info` can
// describe any bag. options.lidar_topic = "none" streams only IMU and GNSS.
std::unique_ptr<SurveyReader> OpenRosbag(const std::string& path, const config::InputOptions& options);

}  // namespace forestinv::io
