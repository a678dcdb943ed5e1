// CDR (XCDR1) serialization of the three sensor_msgs: hand-checked byte
// offsets (alignment counts from the end of the 4-byte encapsulation header),
// both byte orders, round trips, and messages cut short.
#include "forestinv/io/ros2_messages.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "forestinv/core/error.hpp"
#include "forestinv/io/cdr.hpp"

namespace forestinv::io {
namespace {

using ::testing::HasSubstr;

template <class T>
T At(const std::vector<uint8_t>& b, size_t offset, bool big_endian) {
  uint8_t raw[sizeof(T)];
  std::memcpy(raw, b.data() + offset, sizeof(T));
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  T v;
  std::memcpy(&v, raw, sizeof(T));
  return v;
}

RawPointCloud2 SmallCloud(std::vector<uint8_t>* storage) {
  RawPointCloud2 c;
  c.height = 1;
  c.width = 2;
  c.fields = {{"x", 0, kPfFloat32, 1}, {"y", 4, kPfFloat32, 1}, {"z", 8, kPfFloat32, 1}, {"t", 12, kPfUInt32, 1}};
  c.point_step = 16;
  c.row_step = 32;
  storage->resize(32);
  const float xyz[6] = {1, 2, 3, 4, 5, 6};
  const uint32_t t[2] = {0, 50'000'000};
  std::memcpy(storage->data(), xyz, 12);
  std::memcpy(storage->data() + 12, &t[0], 4);
  std::memcpy(storage->data() + 16, xyz + 3, 12);
  std::memcpy(storage->data() + 28, &t[1], 4);
  c.data = storage->data();
  c.data_size = storage->size();
  return c;
}

class CdrByteOrderTest : public ::testing::TestWithParam<bool> {};

TEST_P(CdrByteOrderTest, PointCloud2LayoutMatchesTheHandComputedOffsets) {
  const bool be = GetParam();
  std::vector<uint8_t> storage;
  const RawPointCloud2 cloud = SmallCloud(&storage);
  const int64_t stamp_ns = 1'700'000'123'456'789'012;
  const auto b = EncodePointCloud2Cdr(cloud, stamp_ns, "ab", true, be);
  // Header: 00 01 (LE) or 00 00 (BE), options 00 00.
  EXPECT_EQ(b[0], 0);
  EXPECT_EQ(b[1], be ? 0 : 1);
  EXPECT_EQ(At<int32_t>(b, 4, be), 1'700'000'123);   // stamp.sec
  EXPECT_EQ(At<uint32_t>(b, 8, be), 456'789'012u);   // stamp.nanosec
  EXPECT_EQ(At<uint32_t>(b, 12, be), 3u);            // "ab" + NUL
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(&b[16]), 3), std::string("ab\0", 3));
  EXPECT_EQ(At<uint32_t>(b, 20, be), 1u);  // height: 19 padded to 20 (payload offset 16)
  EXPECT_EQ(At<uint32_t>(b, 24, be), 2u);  // width
  EXPECT_EQ(At<uint32_t>(b, 28, be), 4u);  // 4 fields
  EXPECT_EQ(At<uint32_t>(b, 32, be), 2u);  // "x" + NUL
  EXPECT_EQ(b[36], 'x');
  EXPECT_EQ(At<uint32_t>(b, 40, be), 0u);  // offset: 38 padded to 40
  EXPECT_EQ(b[44], kPfFloat32);            // datatype
  EXPECT_EQ(At<uint32_t>(b, 48, be), 1u);  // count: 45 padded to 48
  const RawPointCloud2 back = ParsePointCloud2Cdr(b.data(), b.size());
  EXPECT_EQ(back.stamp_ns, stamp_ns);
  EXPECT_EQ(back.frame_id, "ab");
  EXPECT_EQ(back.width, 2u);
  ASSERT_EQ(back.fields.size(), 4u);
  EXPECT_EQ(back.fields[3].name, "t");
  EXPECT_EQ(back.fields[3].offset, 12u);
  EXPECT_EQ(back.fields[3].datatype, kPfUInt32);
  EXPECT_EQ(back.point_step, 16u);
  EXPECT_EQ(back.row_step, 32u);
  EXPECT_FALSE(back.is_bigendian);  // the point bytes' order, not the CDR's
  ASSERT_EQ(back.data_size, 32u);
  EXPECT_EQ(std::memcmp(back.data, storage.data(), 32), 0);
}

TEST_P(CdrByteOrderTest, ImuDoublesAlignToEightFromThePayloadStart) {
  const bool be = GetParam();
  ImuSample s;
  s.stamp_ns = 42'000'000'007;
  s.gyro_rad_s = {0.1, -0.2, 0.3};
  s.accel_m_s2 = {0.01, 0.02, 9.81};
  const auto b = EncodeImuCdr(s, 1.0, "imu", be);
  // Header ends at 20 ("imu\0" at 16..19); 20 is payload offset 16, already 8-aligned.
  EXPECT_EQ(At<double>(b, 20, be), 0.0);       // orientation.x
  EXPECT_EQ(At<double>(b, 44, be), 1.0);       // orientation.w
  EXPECT_EQ(At<double>(b, 52, be), -1.0);      // orientation_covariance[0]: no orientation
  EXPECT_EQ(At<double>(b, 124, be), 0.1);      // angular_velocity.x
  EXPECT_EQ(At<double>(b, 220, be), 0.01);     // linear_acceleration.x
  EXPECT_EQ(b.size(), 4 + 16 + 8 * (4 + 9 + 3 + 9 + 3 + 9));
  const ImuSample back = ParseImuCdr(b.data(), b.size());
  EXPECT_EQ(back.stamp_ns, s.stamp_ns);
  EXPECT_EQ(back.gyro_rad_s, s.gyro_rad_s);
  EXPECT_EQ(back.accel_m_s2, s.accel_m_s2);
  EXPECT_FALSE(back.has_orientation);
  // A frame id of another length moves the padding, not the values.
  const auto b2 = EncodeImuCdr(s, 1.0 / 9.80665, "imu_link", be);
  const ImuSample back2 = ParseImuCdr(b2.data(), b2.size());
  EXPECT_DOUBLE_EQ(back2.accel_m_s2.z(), 9.81 / 9.80665);
}

TEST_P(CdrByteOrderTest, NavSatFixRoundTrips) {
  const bool be = GetParam();
  GnssFix f;
  f.stamp_ns = -1'500'000'000;  // before the epoch: sec -2, nanosec 5e8
  f.latitude_deg = 60.1699;
  f.longitude_deg = 24.9384;
  f.altitude_m = 20.5;
  f.status = 2;
  f.position_variance_m2 = {0.25, 0.36, 1.0};
  const auto b = EncodeNavSatFixCdr(f, "gps", be);
  EXPECT_EQ(At<int32_t>(b, 4, be), -2);
  EXPECT_EQ(At<uint32_t>(b, 8, be), 500'000'000u);
  const GnssFix back = ParseNavSatFixCdr(b.data(), b.size());
  EXPECT_EQ(back.stamp_ns, f.stamp_ns);
  EXPECT_EQ(back.status, 2);
  EXPECT_EQ(back.latitude_deg, f.latitude_deg);
  EXPECT_EQ(back.longitude_deg, f.longitude_deg);
  EXPECT_EQ(back.altitude_m, f.altitude_m);
  EXPECT_EQ(back.position_variance_m2, f.position_variance_m2);
}

INSTANTIATE_TEST_SUITE_P(ByteOrders, CdrByteOrderTest, ::testing::Bool(),
                         [](const auto& p) { return std::string(p.param ? "BigEndian" : "LittleEndian"); });

TEST(Ros2Messages, CutShortAndForeignEncodingsThrow) {
  std::vector<uint8_t> storage;
  const auto b = EncodePointCloud2Cdr(SmallCloud(&storage), 0, "lidar", true);
  for (size_t cut : {size_t(0), size_t(3), size_t(30), b.size() - 10}) {
    try {
      ParsePointCloud2Cdr(b.data(), cut);
      ADD_FAILURE() << "no error at " << cut;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::AnyOf(HasSubstr("cut short"), HasSubstr("no header"))) << cut;
    }
  }
  std::vector<uint8_t> pl = b;
  pl[1] = 3;  // PL_CDR_LE: parameter lists, not plain CDR
  EXPECT_THROW(ParsePointCloud2Cdr(pl.data(), pl.size()), Error);
  // A huge field count cannot allocate its way past the end.
  std::vector<uint8_t> bad = b;
  bad[32] = bad[33] = bad[34] = bad[35] = 0xff;  // the field count ("lidar" puts height at 24)
  EXPECT_THROW(ParsePointCloud2Cdr(bad.data(), bad.size()), Error);
}

TEST(Ros2Messages, DefinitionsNameTheirDependencies) {
  EXPECT_THAT(Ros2MessageDefinition(kRos2PointCloud2), HasSubstr("MSG: sensor_msgs/PointField"));
  EXPECT_THAT(Ros2MessageDefinition(kRos2Imu), HasSubstr("MSG: geometry_msgs/Quaternion"));
  EXPECT_THAT(Ros2MessageDefinition(kRos2NavSatFix), HasSubstr("MSG: sensor_msgs/NavSatStatus"));
  EXPECT_EQ(Ros2MessageDefinition("std_msgs/msg/String"), "");
}

}  // namespace
}  // namespace forestinv::io
