#include "forestinv/io/rosbag_messages.hpp"

#include <gtest/gtest.h>
#include <ros/serialization.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstring>
#include <vector>

namespace forestinv::io {
namespace {

namespace ser = ros::serialization;

template <class Message>
std::vector<uint8_t> Serialize(const Message& msg) {
  std::vector<uint8_t> bytes(ser::serializationLength(msg));
  ser::OStream out(bytes.data(), uint32_t(bytes.size()));
  ser::serialize(out, msg);
  return bytes;
}

const std::string kTopic = "/topic";

RawBagMessage Raw(const std::vector<uint8_t>& bytes) {
  return RawBagMessage{&kTopic, 0, bytes.data(), uint32_t(bytes.size())};
}

TEST(RosbagMessages, ImuAtItsHeaderStamp) {
  sensor_msgs::Imu imu;
  imu.header.stamp = ros::Time(1'700'000'000, 123'456'789);
  imu.angular_velocity.x = 0.1;
  imu.angular_velocity.y = -0.2;
  imu.angular_velocity.z = 0.3;
  imu.linear_acceleration.x = 0.5;
  imu.linear_acceleration.z = 1.0;  // in g: left as recorded
  imu.orientation.z = 0.6;
  imu.orientation.w = 0.8;
  imu.orientation_covariance[0] = 0.01;
  const ImuSample s = ParseImu(Raw(Serialize(imu)));
  EXPECT_EQ(s.stamp_ns, 1'700'000'000'123'456'789);
  EXPECT_EQ(s.gyro_rad_s, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(s.accel_m_s2, Eigen::Vector3d(0.5, 0, 1.0));
  EXPECT_TRUE(s.has_orientation);
  EXPECT_EQ(s.orientation_xyzw, Eigen::Vector4d(0, 0, 0.6, 0.8));
  imu.orientation_covariance[0] = -1;  // REP 145: no orientation estimate
  EXPECT_FALSE(ParseImu(Raw(Serialize(imu))).has_orientation);
}

TEST(RosbagMessages, NavSatFixWithItsVariances) {
  sensor_msgs::NavSatFix fix;
  fix.header.stamp = ros::Time(1'700'000'001, 5);
  fix.latitude = 60.1699;
  fix.longitude = 24.9384;
  fix.altitude = 12.5;
  fix.status.status = 2;
  fix.position_covariance = {1, 0.5, 0.5, 0.5, 4, 0.5, 0.5, 0.5, 9};
  const GnssFix g = ParseNavSatFix(Raw(Serialize(fix)));
  EXPECT_EQ(g.stamp_ns, 1'700'000'001'000'000'005);
  EXPECT_EQ(g.latitude_deg, 60.1699);
  EXPECT_EQ(g.longitude_deg, 24.9384);
  EXPECT_EQ(g.altitude_m, 12.5);
  EXPECT_EQ(g.status, 2);
  EXPECT_EQ(g.position_variance_m2, Eigen::Vector3d(1, 4, 9));
}

TEST(RosbagMessages, PointCloud2LayoutPointsIntoTheMessage) {
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = ros::Time(10, 20);
  msg.header.frame_id = "lidar";
  msg.height = 1;
  msg.width = 2;
  for (const char* axis : {"x", "y", "z"}) {
    sensor_msgs::PointField f;
    f.name = axis;
    f.offset = uint32_t(4 * msg.fields.size());
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.is_bigendian = true;
  msg.point_step = 12;
  msg.row_step = 24;
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  msg.data.resize(sizeof xyz);
  std::memcpy(msg.data.data(), xyz, sizeof xyz);
  const std::vector<uint8_t> bytes = Serialize(msg);
  const RawPointCloud2 c = ParsePointCloud2(Raw(bytes));
  EXPECT_EQ(c.stamp_ns, 10'000'000'020);
  EXPECT_EQ(c.frame_id, "lidar");
  EXPECT_EQ(c.height, 1u);
  EXPECT_EQ(c.width, 2u);
  ASSERT_EQ(c.fields.size(), 3u);
  EXPECT_EQ(c.fields[2].name, "z");
  EXPECT_EQ(c.fields[2].offset, 8u);
  EXPECT_EQ(c.fields[2].datatype, kPfFloat32);
  EXPECT_TRUE(c.is_bigendian);
  EXPECT_EQ(c.point_step, 12u);
  EXPECT_EQ(c.row_step, 24u);
  ASSERT_EQ(c.data_size, sizeof xyz);
  // Used in place: the points sit just before the message's last field, is_dense (one byte).
  EXPECT_EQ(c.data, bytes.data() + bytes.size() - 1 - sizeof xyz);
  EXPECT_EQ(std::memcmp(c.data, xyz, sizeof xyz), 0);

  // Cut inside the point data (is_dense, which is not read, and one byte of the points).
  const std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 2);
  EXPECT_THROW(ParsePointCloud2(Raw(cut)), ser::StreamOverrunException);
}

}  // namespace
}  // namespace forestinv::io
