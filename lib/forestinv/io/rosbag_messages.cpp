#include "forestinv/io/rosbag_messages.hpp"

#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <vector>

namespace forestinv::io {
namespace {

namespace ser = ros::serialization;

// IStream only reads, but its constructor takes a mutable pointer.
ser::IStream StreamOf(const RawBagMessage& m) { return ser::IStream(const_cast<uint8_t*>(m.data), m.size); }

template <class Message>
Message Deserialize(const RawBagMessage& m) {
  Message msg;
  ser::IStream s = StreamOf(m);
  ser::deserialize(s, msg);
  return msg;
}

// A serialized PointField takes at least 13 bytes (name length, offset,
// datatype, count). roscpp's vector deserializer resizes to the stored count
// before reading a byte, so a damaged count would allocate up to 4 G fields;
// the count is checked against the bytes left first.
constexpr uint32_t kMinPointFieldBytes = 13;

std::vector<sensor_msgs::PointField> ReadFields(ser::IStream& s) {
  uint32_t n = 0;
  s.next(n);
  if (n > s.getLength() / kMinPointFieldBytes) {
    throw ser::StreamOverrunException(std::to_string(n) + " point fields in " + std::to_string(s.getLength()) +
                                      " bytes");
  }
  std::vector<sensor_msgs::PointField> fields(n);
  for (auto& f : fields) s.next(f);
  return fields;
}

}  // namespace

RawPointCloud2 ParsePointCloud2(const RawBagMessage& m) {
  ser::IStream s = StreamOf(m);
  std_msgs::Header header;
  uint8_t is_bigendian = 0;
  uint32_t data_size = 0;
  RawPointCloud2 c;
  s.next(header);
  s.next(c.height);
  s.next(c.width);
  const std::vector<sensor_msgs::PointField> fields = ReadFields(s);
  s.next(is_bigendian);
  s.next(c.point_step);
  s.next(c.row_step);
  s.next(data_size);
  // The point data is used in place, not copied.
  c.data = s.advance(data_size);
  c.data_size = data_size;
  c.stamp_ns = int64_t(header.stamp.toNSec());
  c.frame_id = header.frame_id;
  c.is_bigendian = is_bigendian != 0;
  for (const auto& f : fields) c.fields.push_back({f.name, f.offset, f.datatype, f.count});
  return c;
}

ImuSample ParseImu(const RawBagMessage& m) {
  const auto imu = Deserialize<sensor_msgs::Imu>(m);
  ImuSample out;
  out.stamp_ns = int64_t(imu.header.stamp.toNSec());
  out.gyro_rad_s << imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z;
  out.accel_m_s2 << imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z;
  // REP 145: orientation_covariance[0] = -1 means no orientation estimate.
  out.has_orientation = imu.orientation_covariance[0] != -1.0;
  out.orientation_xyzw << imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w;
  return out;
}

GnssFix ParseNavSatFix(const RawBagMessage& m) {
  const auto fix = Deserialize<sensor_msgs::NavSatFix>(m);
  GnssFix out;
  out.stamp_ns = int64_t(fix.header.stamp.toNSec());
  out.latitude_deg = fix.latitude;
  out.longitude_deg = fix.longitude;
  out.altitude_m = fix.altitude;
  out.status = fix.status.status;
  out.position_variance_m2 << fix.position_covariance[0], fix.position_covariance[4], fix.position_covariance[8];
  return out;
}

}  // namespace forestinv::io
