#include "forestinv/io/rosbag_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "forestinv/io/imu_units.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::ScratchDir;
using ::testing::StartsWith;

constexpr int64_t kStartNs = 1'700'000'000'123'456'789;
constexpr int64_t kScanPeriodNs = 100'000'000;  // 10 Hz
constexpr int64_t kImuPeriodNs = 5'000'000;     // 200 Hz
constexpr int kScans = 5;
constexpr size_t kPointsPerScan = 400;
constexpr int kImuSamples = 200;  // 1 s
constexpr int kFixes = 2;

using ::forestinv::testing::ErrorOf;

// Scan k of a survey: points 2-30 m away, offsets over ~0.1 s that are not
// multiples of anything, rings 0-63 and Livox tags, all varying with k.
ScanPoints MakeScan(int k) {
  ScanPoints s;
  s.stamp_ns = kStartNs + k * kScanPeriodNs;
  s.frame_id = "lidar";
  for (size_t i = 0; i < kPointsPerScan; ++i) {
    const double azimuth = 0.0157 * double(i) + 0.1 * k;
    const double range = 2.0 + 28.0 * double((i * 7919 + size_t(k) * 131) % 1000) / 1000.0;
    s.xyz_m.emplace_back(float(range * std::cos(azimuth)), float(range * std::sin(azimuth)),
                         float(0.37 * std::sin(0.11 * double(i)) - 1.3));
    s.intensity.push_back(float((i + size_t(k)) % 256) + 0.25f);
    s.time_offset_ns.push_back(int64_t(i) * 250'000 + int64_t((i * 7919) % 1000) + k);
    s.ring.push_back(uint16_t((i + size_t(k)) % 64));
    s.tag.push_back(uint8_t((i % 3) * 0x10));
  }
  return s;
}

LabelPoints MakeLabels(const ScanPoints& scan) {
  LabelPoints l;
  l.xyz_m = scan.xyz_m;
  for (size_t i = 0; i < scan.xyz_m.size(); ++i) {
    l.label.push_back(uint8_t(i % 7));
    l.tree_id.push_back(i % 5 == 0 ? -1 : int32_t(i / 5));
  }
  return l;
}

// Still with a little vibration, so |accel| stays within 0.3 % of g.
ImuSample MakeImu(int j) {
  const double t = j * kImuPeriodNs * 1e-9;
  ImuSample s;
  s.stamp_ns = kStartNs + j * kImuPeriodNs;
  s.accel_m_s2 =
      Eigen::Vector3d(0.1 * std::sin(3 * t), 0.05 * std::cos(2 * t), 9.80665 + 0.02 * std::sin(5 * t));
  s.gyro_rad_s = Eigen::Vector3d(0.01 * std::sin(t), -0.02, 0.005 + 0.0001 * j);
  s.has_orientation = j % 2 == 0;
  if (s.has_orientation) s.orientation_xyzw = Eigen::Vector4d(0.1, -0.2, 0.3, 0.9).normalized();
  return s;
}

GnssFix MakeFix(int j) {
  GnssFix f;
  f.stamp_ns = kStartNs + j * 500'000'000;
  f.latitude_deg = 60.1699 + 1e-6 * j;
  f.longitude_deg = 24.9384 - 2e-6 * j;
  f.altitude_m = 21.5 + j;
  f.status = j % 2 == 0 ? 0 : 2;
  f.position_variance_m2 = Eigen::Vector3d(0.04, 0.05, 0.09) * (j + 1);
  return f;
}

// How far a decoded time offset may be from the written one: what the
// layout's field stores, plus the decoder's own rounding of the origin.
double TimeToleranceNs(DriverLayout layout, int64_t stamp_ns, int64_t offset_ns) {
  switch (layout) {
    case DriverLayout::kOuster:
      return 1e-6;  // integer nanoseconds: exact
    case DriverLayout::kVelodyne: {
      const float s = float(offset_ns * 1e-9);  // float32 seconds: half an ulp of the offset
      return (std::nextafter(s, 1.0f) - s) * 1e9;
    }
    case DriverLayout::kLivoxRos2Driver: {
      // float64 absolute ns: half an ulp when stored, half when the decoder
      // subtracts the stamp converted to double.
      // (+1e-6: the bound is reached when both round by exactly half.)
      const double abs_ns = double(stamp_ns + offset_ns);
      return std::nextafter(abs_ns, 1e300) - abs_ns + 1e-6;
    }
    case DriverLayout::kHesai: {
      // float64 absolute s: half an ulp when stored; the decoder's origin
      // double(stamp_ns) * 1e-9 rounds twice (half an ulp of the ns, then of the s).
      const double abs_s = double(stamp_ns + offset_ns) * 1e-9;
      const double stamp = double(stamp_ns);
      return 1.5 * (std::nextafter(abs_s, 1e300) - abs_s) * 1e9 +
             0.5 * (std::nextafter(stamp, 1e300) - stamp) + 1e-6;
    }
  }
  return 0;
}

struct Read {
  std::vector<Scan> scans;
  std::vector<ImuSample> imu;
  std::vector<GnssFix> gnss;
};

Read Drain(SurveyReader& reader) {
  Read r;
  LogMessage m;
  while (reader.Next(&m)) {
    if (m.kind == LogMessage::Kind::kScan) r.scans.push_back(std::move(m.scan));
    if (m.kind == LogMessage::Kind::kImu) r.imu.push_back(m.imu);
    if (m.kind == LogMessage::Kind::kGnss) r.gnss.push_back(m.gnss);
  }
  return r;
}

// A survey as a recorder writes it: in receive-time order, each scan a
// little after its sweep ends, IMU as it arrives, GNSS in between.
void WriteSurvey(const std::string& path, DriverLayout layout, BagCompression compression,
                 double accel_scale) {
  RosbagWriter bag(path, compression);
  int next_imu = 0, next_fix = 0;
  auto write_until = [&](int64_t receive_ns) {
    for (; next_imu < kImuSamples && MakeImu(next_imu).stamp_ns <= receive_ns; ++next_imu) {
      bag.WriteImu("/imu", MakeImu(next_imu).stamp_ns, MakeImu(next_imu), accel_scale, "imu");
    }
    for (; next_fix < kFixes && MakeFix(next_fix).stamp_ns <= receive_ns; ++next_fix) {
      bag.WriteNavSatFix("/fix", MakeFix(next_fix).stamp_ns + 20'000'000, MakeFix(next_fix), "gnss");
    }
  };
  for (int k = 0; k < kScans; ++k) {
    const ScanPoints scan = MakeScan(k);
    const int64_t receive_ns = scan.stamp_ns + kScanPeriodNs + 1'000'000;
    write_until(receive_ns);
    bag.WritePointCloud2("/points", receive_ns, EncodeScan(scan, layout), scan.stamp_ns, scan.frame_id);
  }
  write_until(std::numeric_limits<int64_t>::max());
  EXPECT_EQ(bag.MessagesWritten(), uint64_t(kScans + kImuSamples + kFixes));
  bag.Close();
}

using Case = std::tuple<DriverLayout, BagCompression, bool /*accel in g*/>;

class RosbagWriterRoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RosbagWriterRoundTrip, OpenSurveyReadsBackEveryValue) {
  const auto [layout, compression, in_g] = GetParam();
  ScratchDir dir;
  const std::string path = dir / "survey.bag";
  WriteSurvey(path, layout, compression, in_g ? 1.0 / kStandardGravityMs2 : 1.0);

  auto reader = OpenSurvey(path, {});
  const LogSummary& s = reader->Summary();
  EXPECT_EQ(s.format, "ROS1 bag v2.0");
  EXPECT_EQ(s.compression, BagCompressionName(compression));
  EXPECT_TRUE(s.warnings.empty()) << ::testing::PrintToString(s.warnings);
  EXPECT_EQ(s.lidar_topic, "/points");
  EXPECT_EQ(s.imu_topic, "/imu");
  EXPECT_EQ(s.gnss_topic, "/fix");
  std::set<std::tuple<std::string, std::string, uint64_t>> topics;
  for (const auto& t : s.topics) topics.emplace(t.name, t.type, t.message_count);
  EXPECT_EQ(topics, (std::set<std::tuple<std::string, std::string, uint64_t>>{
                        {"/points", "sensor_msgs/PointCloud2", kScans},
                        {"/imu", "sensor_msgs/Imu", kImuSamples},
                        {"/fix", "sensor_msgs/NavSatFix", kFixes}}));
  EXPECT_THAT(s.point_time_convention, StartsWith(std::string(DriverLayoutName(layout)) + ": "));
  const EncodedCloud reference = EncodeScan(MakeScan(0), layout);
  ASSERT_EQ(s.point_fields.size(), reference.layout.fields.size());
  for (size_t f = 0; f < s.point_fields.size(); ++f) {
    EXPECT_EQ(s.point_fields[f].name, reference.layout.fields[f].name);
    EXPECT_EQ(s.point_fields[f].type, PointFieldCodeName(reference.layout.fields[f].datatype));
  }
  EXPECT_EQ(s.imu_accel_unit, in_g ? "g" : "m/s2");
  EXPECT_NEAR(s.imu_gravity_norm, in_g ? 1.0 : kStandardGravityMs2, in_g ? 0.003 : 0.03);

  const Read r = Drain(*reader);
  ASSERT_EQ(r.scans.size(), size_t(kScans));
  for (int k = 0; k < kScans; ++k) {
    const ScanPoints truth = MakeScan(k);
    const Scan& scan = r.scans[k];
    EXPECT_EQ(scan.stamp_ns, truth.stamp_ns);
    EXPECT_EQ(scan.frame_id, "lidar");
    ASSERT_TRUE(scan.has_point_time);
    ASSERT_EQ(scan.cloud.size(), kPointsPerScan);
    const auto& t = scan.cloud.Field(fields::kTimeOffsetNs);
    const auto& intensity = scan.cloud.Field(fields::kIntensity);
    const auto& ring = scan.cloud.Field(fields::kRing);
    for (size_t i = 0; i < kPointsPerScan; ++i) {
      ASSERT_EQ(scan.cloud.xyz[i], truth.xyz_m[i].cast<double>()) << "scan " << k << " point " << i;
      ASSERT_EQ(intensity[i], double(truth.intensity[i])) << i;
      ASSERT_EQ(ring[i], double(truth.ring[i])) << i;
      ASSERT_NEAR(t[i], double(truth.time_offset_ns[i]),
                  TimeToleranceNs(layout, truth.stamp_ns, truth.time_offset_ns[i]))
          << "scan " << k << " point " << i;
    }
    if (layout == DriverLayout::kLivoxRos2Driver) {
      const auto& tag = scan.cloud.Field(fields::kTag);
      for (size_t i = 0; i < kPointsPerScan; ++i) ASSERT_EQ(tag[i], double(truth.tag[i])) << i;
    }
    if (layout == DriverLayout::kOuster) {
      const auto& reflectivity = scan.cloud.Field("reflectivity");
      for (size_t i = 0; i < kPointsPerScan; ++i) ASSERT_EQ(reflectivity[i], double((i + k) % 256)) << i;
    }
  }
  ASSERT_EQ(r.imu.size(), size_t(kImuSamples));
  for (int j = 0; j < kImuSamples; ++j) {
    const ImuSample truth = MakeImu(j);
    const ImuSample& got = r.imu[j];
    EXPECT_EQ(got.stamp_ns, truth.stamp_ns);
    EXPECT_EQ(got.gyro_rad_s, truth.gyro_rad_s);
    // Stored in g, back to m/s² through the detected unit: one rounding each way.
    EXPECT_LE((got.accel_m_s2 - truth.accel_m_s2).norm(), in_g ? 1e-14 : 0.0) << j;
    EXPECT_EQ(got.has_orientation, truth.has_orientation);
    if (truth.has_orientation) {
      EXPECT_EQ(got.orientation_xyzw, truth.orientation_xyzw);
    }
  }
  ASSERT_EQ(r.gnss.size(), size_t(kFixes));
  for (int j = 0; j < kFixes; ++j) {
    const GnssFix truth = MakeFix(j);
    EXPECT_EQ(r.gnss[j].stamp_ns, truth.stamp_ns);
    EXPECT_EQ(r.gnss[j].latitude_deg, truth.latitude_deg);
    EXPECT_EQ(r.gnss[j].longitude_deg, truth.longitude_deg);
    EXPECT_EQ(r.gnss[j].altitude_m, truth.altitude_m);
    EXPECT_EQ(r.gnss[j].status, truth.status);
    EXPECT_EQ(r.gnss[j].position_variance_m2, truth.position_variance_m2);
  }
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  const auto [layout, compression, in_g] = info.param;
  return std::string(DriverLayoutName(layout)) + "_" + BagCompressionName(compression) +
         (in_g ? "_g" : "_ms2");
}

INSTANTIATE_TEST_SUITE_P(
    LayoutsCompressionsUnits, RosbagWriterRoundTrip,
    ::testing::Combine(::testing::Values(DriverLayout::kLivoxRos2Driver, DriverLayout::kVelodyne,
                                         DriverLayout::kOuster, DriverLayout::kHesai),
                       ::testing::Values(BagCompression::kNone, BagCompression::kBz2, BagCompression::kLz4),
                       ::testing::Bool()),
    CaseName);

// What `rosbag info`, rqt_bag and rosbag play rely on: each connection names
// its type with the right md5sum and the full definition, and every message
// instantiates as that type.
TEST(RosbagWriter, ConnectionsCarryTypeMd5sumAndDefinition) {
  ScratchDir dir;
  const std::string path = dir / "survey.bag";
  WriteSurvey(path, DriverLayout::kOuster, BagCompression::kLz4, 1.0);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  std::set<std::string> seen;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) {
    seen.insert(c->topic);
    ASSERT_TRUE(c->header);
    EXPECT_EQ(c->header->at("topic"), c->topic);
    EXPECT_EQ(c->header->at("type"), c->datatype);
    EXPECT_EQ(c->header->at("md5sum"), c->md5sum);
    EXPECT_EQ(c->header->at("message_definition"), c->msg_def);
    EXPECT_EQ(c->header->at("callerid"), "/forestinv");
    EXPECT_EQ(c->header->at("latching"), "0");
    if (c->topic == "/points") {
      EXPECT_EQ(c->datatype, "sensor_msgs/PointCloud2");
      EXPECT_EQ(c->md5sum, ros::message_traits::MD5Sum<sensor_msgs::PointCloud2>::value());
      EXPECT_EQ(c->msg_def, ros::message_traits::Definition<sensor_msgs::PointCloud2>::value());
    } else if (c->topic == "/imu") {
      EXPECT_EQ(c->datatype, "sensor_msgs/Imu");
      EXPECT_EQ(c->md5sum, ros::message_traits::MD5Sum<sensor_msgs::Imu>::value());
      EXPECT_EQ(c->msg_def, ros::message_traits::Definition<sensor_msgs::Imu>::value());
    } else {
      EXPECT_EQ(c->datatype, "sensor_msgs/NavSatFix");
      EXPECT_EQ(c->md5sum, ros::message_traits::MD5Sum<sensor_msgs::NavSatFix>::value());
      EXPECT_EQ(c->msg_def, ros::message_traits::Definition<sensor_msgs::NavSatFix>::value());
    }
  }
  EXPECT_EQ(seen, (std::set<std::string>{"/points", "/imu", "/fix"}));
  EXPECT_EQ(view.size(), uint32_t(kScans + kImuSamples + kFixes));
  EXPECT_EQ(view.getBeginTime().toNSec(), uint64_t(kStartNs));
  int clouds = 0;
  for (const rosbag::MessageInstance& m : view) {
    if (auto cloud = m.instantiate<sensor_msgs::PointCloud2>()) {
      EXPECT_EQ(cloud->point_step, 48u);
      EXPECT_EQ(cloud->width, kPointsPerScan);
      EXPECT_EQ(cloud->data.size(), size_t(cloud->row_step) * cloud->height);
      EXPECT_TRUE(cloud->is_dense);
      // Record time after the sweep, header stamp at its start.
      EXPECT_EQ(m.getTime().toNSec(), cloud->header.stamp.toNSec() + kScanPeriodNs + 1'000'000);
      ++clouds;
    } else if (auto imu = m.instantiate<sensor_msgs::Imu>()) {
      EXPECT_EQ(imu->header.frame_id, "imu");
      EXPECT_EQ(imu->orientation_covariance[0] == -1.0, imu->orientation.x == 0.0);
    } else {
      auto fix = m.instantiate<sensor_msgs::NavSatFix>();
      ASSERT_TRUE(fix);
      EXPECT_EQ(fix->position_covariance_type, sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN);
      EXPECT_EQ(fix->status.service, sensor_msgs::NavSatStatus::SERVICE_GPS);
    }
  }
  EXPECT_EQ(clouds, kScans);
}

// The simulator's truth rides on its own topic, aligned point for point with
// the scan of the same stamp.
TEST(RosbagWriter, LabelCloudRoundTripsThroughRosbagStorage) {
  ScratchDir dir;
  const std::string path = dir / "labels.bag";
  {
    RosbagWriter bag(path, BagCompression::kBz2);
    for (int k = 0; k < 3; ++k) {
      const ScanPoints scan = MakeScan(k);
      const int64_t receive_ns = scan.stamp_ns + kScanPeriodNs;
      bag.WritePointCloud2("/points", receive_ns, EncodeScan(scan, DriverLayout::kVelodyne), scan.stamp_ns,
                           "lidar");
      bag.WritePointCloud2("/truth/labels", receive_ns, EncodeLabels(MakeLabels(scan)), scan.stamp_ns,
                           "lidar");
    }
    bag.Close();
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery("/truth/labels"));
  ASSERT_EQ(view.size(), 3u);
  int k = 0;
  for (const rosbag::MessageInstance& m : view) {
    const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(cloud);
    const ScanPoints scan = MakeScan(k);
    const LabelPoints truth = MakeLabels(scan);
    EXPECT_EQ(int64_t(cloud->header.stamp.toNSec()), scan.stamp_ns);
    EXPECT_EQ(cloud->header.frame_id, "lidar");
    ASSERT_EQ(cloud->width, kPointsPerScan);
    ASSERT_EQ(cloud->height, 1u);
    ASSERT_EQ(cloud->point_step, 20u);
    ASSERT_EQ(cloud->fields.size(), 5u);
    EXPECT_EQ(cloud->fields[3].name, "label");
    EXPECT_EQ(cloud->fields[3].datatype, sensor_msgs::PointField::UINT8);
    EXPECT_EQ(cloud->fields[4].name, "tree_id");
    EXPECT_EQ(cloud->fields[4].offset, 16u);
    EXPECT_EQ(cloud->fields[4].datatype, sensor_msgs::PointField::INT32);
    for (size_t i = 0; i < kPointsPerScan; ++i) {
      const uint8_t* p = cloud->data.data() + i * 20;
      float xyz[3];
      int32_t tree_id;
      std::memcpy(xyz, p, sizeof(xyz));
      std::memcpy(&tree_id, p + 16, sizeof(tree_id));
      ASSERT_EQ(Eigen::Vector3f(xyz[0], xyz[1], xyz[2]), truth.xyz_m[i]) << i;
      ASSERT_EQ(p[12], truth.label[i]) << i;
      ASSERT_EQ(tree_id, truth.tree_id[i]) << i;
    }
    ++k;
  }
  // With the scan topic named, the survey reader ignores the truth topic.
  config::InputOptions options;
  options.lidar_topic = "/points";
  auto reader = OpenSurvey(path, options);
  const Read r = Drain(*reader);
  ASSERT_EQ(r.scans.size(), 3u);
  EXPECT_EQ(r.scans[2].cloud.xyz[7], MakeScan(2).xyz_m[7].cast<double>());
}

TEST(RosbagWriter, UnwritablePathIsAnErrorNamingIt) {
  ScratchDir dir;
  const std::string path = dir / "no_such_folder/survey.bag";
  EXPECT_THAT(ErrorOf([&] { RosbagWriter bag(path, BagCompression::kLz4); }),
              AllOf(StartsWith(path + ": "), HasSubstr("cannot create a ROS bag")));
}

TEST(RosbagWriter, DestructorClosesTheBag) {
  ScratchDir dir;
  const std::string path = dir / "unclosed.bag";
  {
    RosbagWriter bag(path, BagCompression::kNone);
    for (int j = 0; j < 20; ++j) bag.WriteImu("/imu", MakeImu(j).stamp_ns, MakeImu(j), 1.0, "imu");
  }
  config::InputOptions options;
  options.lidar_topic = "none";  // an IMU-only bag
  auto reader = OpenSurvey(path, options);
  EXPECT_EQ(Drain(*reader).imu.size(), 20u);
}

TEST(RosbagWriter, WritingAfterCloseIsAnErrorAndCloseIsIdempotent) {
  ScratchDir dir;
  const std::string path = dir / "closed.bag";
  RosbagWriter bag(path, BagCompression::kNone);
  EXPECT_EQ(bag.path(), path);
  bag.WriteImu("/imu", kStartNs, MakeImu(0), 1.0, "imu");
  bag.Close();
  EXPECT_NO_THROW(bag.Close());
  EXPECT_THAT(ErrorOf([&] { bag.WriteImu("/imu", kStartNs + 1, MakeImu(1), 1.0, "imu"); }),
              AllOf(StartsWith(path + ": /imu"), HasSubstr("closed")));
  EXPECT_EQ(bag.MessagesWritten(), 1u);
}

TEST(RosbagWriter, RejectsWhatABagCannotHold) {
  ScratchDir dir;
  const std::string path = dir / "bad.bag";
  RosbagWriter bag(path, BagCompression::kLz4);
  EXPECT_THAT(ErrorOf([&] { bag.WriteImu("/imu", 0, MakeImu(0), 1.0, "imu"); }),
              AllOf(StartsWith(path + ": /imu"), HasSubstr("must be positive")));
  ImuSample early = MakeImu(0);
  early.stamp_ns = -1;
  EXPECT_THAT(ErrorOf([&] { bag.WriteImu("/imu", kStartNs, early, 1.0, "imu"); }),
              HasSubstr("header stamp -1 ns"));
  EXPECT_THAT(ErrorOf([&] { bag.WriteImu("/imu", kStartNs, MakeImu(0), 0.0, "imu"); }),
              HasSubstr("accel_scale"));
  bag.WriteImu("/imu", kStartNs, MakeImu(0), 1.0, "imu");
  EXPECT_THAT(ErrorOf([&] { bag.WriteNavSatFix("/imu", kStartNs, MakeFix(0), "gnss"); }),
              AllOf(StartsWith(path + ": /imu"), HasSubstr("already holds sensor_msgs/Imu"),
                    HasSubstr("sensor_msgs/NavSatFix")));
  EncodedCloud cloud = EncodeScan(MakeScan(0), DriverLayout::kHesai);
  cloud.data.resize(cloud.data.size() - 1);
  EXPECT_THAT(ErrorOf([&] { bag.WritePointCloud2("/points", kStartNs, cloud, kStartNs, "lidar"); }),
              AllOf(StartsWith(path + ": /points"), HasSubstr("bytes of data")));
  EXPECT_EQ(bag.MessagesWritten(), 1u);
  bag.Close();
}

TEST(RosbagWriter, RawCloudIsWrittenNotDense) {
  ScratchDir dir;
  const std::string path = dir / "raw.bag";
  const EncodedCloud encoded = EncodeScan(MakeScan(0), DriverLayout::kLivoxRos2Driver);
  {
    RosbagWriter bag(path, BagCompression::kNone);
    // The header given here wins over the cloud's own stamp and frame.
    bag.WritePointCloud2("/points", kStartNs + 1, encoded.View(), kStartNs + 7, "livox_frame");
    bag.Close();
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  ASSERT_EQ(view.size(), 1u);
  const auto cloud = view.begin()->instantiate<sensor_msgs::PointCloud2>();
  ASSERT_TRUE(cloud);
  EXPECT_FALSE(cloud->is_dense);
  EXPECT_EQ(int64_t(cloud->header.stamp.toNSec()), kStartNs + 7);
  EXPECT_EQ(cloud->header.frame_id, "livox_frame");
  EXPECT_EQ(cloud->data, encoded.data);
}

TEST(RosbagWriter, CompressionNamesRoundTrip) {
  for (const BagCompression c : {BagCompression::kNone, BagCompression::kBz2, BagCompression::kLz4}) {
    EXPECT_EQ(ParseBagCompression(BagCompressionName(c)), c);
  }
  EXPECT_THAT(ErrorOf([] { ParseBagCompression("zstd"); }),
              AllOf(HasSubstr("\"zstd\""), HasSubstr("none, bz2 or lz4")));
}

}  // namespace
}  // namespace forestinv::io
