#pragma once
// The ROS 2 messages forestinv reads, from their CDR bytes to forestinv types
// (sensor_msgs/msg/PointCloud2 with its points used in place, Imu, NavSatFix),
// and back, for the writers. The same RawPointCloud2 the ROS 1 reader fills,
// so decoding, per-point time detection and every stage work unchanged.
// Parsers throw Error("message cut short (...)") without a path; the reader
// names the file and message.
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::io {

inline constexpr const char* kRos2PointCloud2 = "sensor_msgs/msg/PointCloud2";
inline constexpr const char* kRos2Imu = "sensor_msgs/msg/Imu";
inline constexpr const char* kRos2NavSatFix = "sensor_msgs/msg/NavSatFix";

// Its data points into `data`.
RawPointCloud2 ParsePointCloud2Cdr(const uint8_t* data, size_t size);
// Acceleration as recorded; has_orientation is false when orientation_covariance[0] = -1 (REP 145).
ImuSample ParseImuCdr(const uint8_t* data, size_t size);
GnssFix ParseNavSatFixCdr(const uint8_t* data, size_t size);

// Serialized like rmw does; `big_endian` picks the CDR byte order (the point
// bytes keep cloud.is_bigendian's).
std::vector<uint8_t> EncodePointCloud2Cdr(const RawPointCloud2& cloud, int64_t header_stamp_ns,
                                          const std::string& frame_id, bool is_dense, bool big_endian = false);
// The stored acceleration is sample.accel_m_s2 * accel_scale (1 / 9.80665 for g).
std::vector<uint8_t> EncodeImuCdr(const ImuSample& sample, double accel_scale, const std::string& frame_id,
                                  bool big_endian = false);
std::vector<uint8_t> EncodeNavSatFixCdr(const GnssFix& fix, const std::string& frame_id, bool big_endian = false);

// The ros2msg definition (with its dependencies) of one of the three types,
// as MCAP schemas carry it; "" for any other type.
std::string Ros2MessageDefinition(const std::string& type);

}  // namespace forestinv::io
