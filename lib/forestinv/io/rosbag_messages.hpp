#pragma once
// The ROS 1 messages the bag reader understands, from their serialized bytes
// to forestinv types: sensor_msgs/PointCloud2 (its layout, the points used in
// place), Imu and NavSatFix. ROS types stay inside the .cpp. A message cut
// short throws ros::serialization::StreamOverrunException, which the reader
// turns into an Error naming the message.
#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/rosbag_backend.hpp"

namespace forestinv::io {

// The layout of a sensor_msgs/PointCloud2; its data points into `m`.
RawPointCloud2 ParsePointCloud2(const RawBagMessage& m);

// A sensor_msgs/Imu at its header stamp, acceleration as recorded (the caller
// converts g); has_orientation is false when orientation_covariance[0] = -1 (REP 145).
ImuSample ParseImu(const RawBagMessage& m);

// A sensor_msgs/NavSatFix at its header stamp, with the diagonal of its covariance.
GnssFix ParseNavSatFix(const RawBagMessage& m);

}  // namespace forestinv::io
