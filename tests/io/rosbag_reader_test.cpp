#include "forestinv/io/rosbag_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/core/error.hpp"
#include "support/bag_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::AllOf;
using testing::BagCompression;
using ::testing::Contains;
using ::testing::HasSubstr;
using testing::PointConvention;
using testing::ScratchDir;
using ::testing::StartsWith;
using testing::SurveySpec;

struct Drained {
  std::vector<LogMessage> messages;
  size_t scans = 0, imu = 0, gnss = 0;
};

Drained Drain(SurveyReader& reader) {
  Drained d;
  LogMessage m;
  while (reader.Next(&m)) {
    d.scans += m.kind == LogMessage::Kind::kScan;
    d.imu += m.kind == LogMessage::Kind::kImu;
    d.gnss += m.kind == LogMessage::Kind::kGnss;
    d.messages.push_back(std::move(m));
  }
  return d;
}

using ::forestinv::testing::ErrorOf;

std::string DrainError(const std::string& path, const config::InputOptions& options = {}) {
  return ErrorOf([&] {
    auto reader = OpenSurvey(path, options);
    Drain(*reader);
  });
}

bool AnyContains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines) {
    if (l.find(text) != std::string::npos) return true;
  }
  return false;
}

class RosbagReaderConvention : public ::testing::TestWithParam<PointConvention> {};

TEST_P(RosbagReaderConvention, StreamsEverySensorInStampOrder) {
  ScratchDir dir;
  SurveySpec spec;
  spec.convention = GetParam();
  const std::string path = dir / "survey.bag";
  const auto counts = WriteSurveyBag(path, spec);
  auto reader = OpenSurvey(path, {});
  const LogSummary& s = reader->Summary();
  EXPECT_EQ(s.path, path);
  EXPECT_EQ(s.format, "ROS1 bag v2.0");
  EXPECT_EQ(s.compression, "lz4");
  EXPECT_EQ(s.size_bytes, std::filesystem::file_size(path));
  EXPECT_EQ(s.lidar_topic, "/points");
  EXPECT_EQ(s.imu_topic, "/imu");
  EXPECT_EQ(s.gnss_topic, "/fix");
  ASSERT_EQ(s.topics.size(), 3u);
  EXPECT_NEAR(s.DurationS(), 2.0, 0.11);
  EXPECT_EQ(s.imu_accel_unit, "m/s2");
  EXPECT_NEAR(s.imu_gravity_norm, 9.80665, 0.01);
  EXPECT_THAT(s.point_time_convention, StartsWith(std::string(testing::ConventionName(GetParam())) + ": "));
  EXPECT_EQ(s.point_fields.front().name, "x");
  EXPECT_EQ(s.point_fields.front().type, "float32");
  EXPECT_FALSE(AnyContains(s.warnings, "clocks differ"));
  EXPECT_EQ(AnyContains(s.warnings, "NO PER-POINT TIME"), GetParam() == PointConvention::kNoTime);

  const Drained d = Drain(*reader);
  EXPECT_EQ(d.scans, counts.scans);
  EXPECT_EQ(d.imu, counts.imu);
  EXPECT_EQ(d.gnss, counts.gnss);
  EXPECT_EQ(reader->Stats().scans, counts.scans);
  EXPECT_EQ(reader->Stats().imu_samples, counts.imu);
  EXPECT_EQ(reader->Stats().gnss_fixes, counts.gnss);
  EXPECT_FALSE(reader->Stats().truncated);
  // Scans arrive 0.1 s after their stamp, behind later IMU samples; the reader
  // releases everything in stamp order.
  for (size_t i = 1; i < d.messages.size(); ++i) {
    ASSERT_LE(d.messages[i - 1].stamp_ns, d.messages[i].stamp_ns) << "message " << i;
  }
  for (const auto& m : d.messages) {
    if (m.kind == LogMessage::Kind::kScan) {
      ASSERT_EQ(m.scan.cloud.size(), spec.points_per_scan);
      ASSERT_EQ(m.scan.has_point_time, GetParam() != PointConvention::kNoTime);
      if (m.scan.has_point_time) {
        const auto& t = m.scan.cloud.Field(fields::kTimeOffsetNs);
        EXPECT_NEAR(t.front(), 0.0, 300.0);
        EXPECT_NEAR(t.back(), 0.1e9 * (spec.points_per_scan - 1) / spec.points_per_scan, 300.0);
      }
    } else if (m.kind == LogMessage::Kind::kImu) {
      ASSERT_NEAR(m.imu.accel_m_s2.norm(), 9.80665, 0.01);
      ASSERT_NEAR(m.imu.gyro_rad_s.y(), -0.002, 1e-12);
      ASSERT_FALSE(m.imu.has_orientation);
    } else {
      ASSERT_NEAR(m.gnss.latitude_deg, 60.1699, 1e-4);
      ASSERT_NEAR(m.gnss.position_variance_m2.z(), 0.09, 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(All, RosbagReaderConvention,
                         ::testing::Values(PointConvention::kVelodyne, PointConvention::kOuster,
                                           PointConvention::kLivox, PointConvention::kHesai,
                                           PointConvention::kNoTime),
                         [](const auto& test_info) {
                           return std::string(testing::ConventionName(test_info.param));
                         });

TEST(RosbagReader, EachCompressionAndBigEndian) {
  for (const auto& [compression, name] : {std::pair{BagCompression::kNone, "none"},
                                          {BagCompression::kBz2, "bz2"},
                                          {BagCompression::kLz4, "lz4"}}) {
    ScratchDir dir;
    SurveySpec spec;
    spec.compression = compression;
    spec.big_endian = compression == BagCompression::kBz2;
    const auto counts = WriteSurveyBag(dir / "survey.bag", spec);
    auto reader = OpenSurvey(dir / "survey.bag", {});
    EXPECT_EQ(reader->Summary().compression, name);
    const Drained d = Drain(*reader);
    EXPECT_EQ(d.scans + d.imu + d.gnss, counts.scans + counts.imu + counts.gnss) << name;
    EXPECT_NEAR(d.messages.back().stamp_ns * 1e-9, spec.start_ns * 1e-9 + 1.995, 1e-6);
  }
}

TEST(RosbagReader, ImuInGIsConverted) {
  ScratchDir dir;
  SurveySpec spec;
  spec.imu_in_g = true;
  WriteSurveyBag(dir / "g.bag", spec);
  auto reader = OpenSurvey(dir / "g.bag", {});
  EXPECT_EQ(reader->Summary().imu_accel_unit, "g");
  EXPECT_NEAR(reader->Summary().imu_gravity_norm, 1.0, 0.001);
  size_t imu = 0;
  for (const auto& m : Drain(*reader).messages) {
    if (m.kind != LogMessage::Kind::kImu) continue;
    ASSERT_NEAR(m.imu.accel_m_s2.norm(), 9.80665, 0.01);
    ++imu;
  }
  EXPECT_EQ(imu, 400u);
  // Forced to m/s² the same bag reads 1.0 (the user said so).
  config::InputOptions options;
  options.imu_accel_unit = "m/s2";
  auto forced = OpenSurvey(dir / "g.bag", options);
  EXPECT_EQ(forced->Summary().imu_accel_unit, "m/s2");
}

TEST(RosbagReader, ImuUnitThatFitsNothingFailsTheRun) {
  ScratchDir dir;
  const std::string path = dir / "odd_imu.bag";
  {
    testing::BagWriter w(path, BagCompression::kNone);
    for (int j = 0; j < 100; ++j) {
      const int64_t t = 1'000'000'000'000 + j * 10'000'000;
      w.WriteImu("/imu", t, t, Eigen::Vector3d(0, 0, 4.2), Eigen::Vector3d::Zero());
    }
  }
  config::InputOptions options;
  options.lidar_topic = "none";
  auto reader = OpenSurvey(path, options);
  EXPECT_EQ(reader->Summary().imu_accel_unit, "");
  EXPECT_TRUE(AnyContains(reader->Summary().warnings, "cannot tell the IMU acceleration unit"));
  EXPECT_THAT(DrainError(path, options),
              AllOf(StartsWith(path + ": /imu: cannot tell the IMU acceleration unit"), HasSubstr("is 4.2"),
                    HasSubstr("set input.imu_accel_unit to g or m/s2")));
  options.imu_accel_unit = "m/s2";
  auto forced = OpenSurvey(path, options);
  EXPECT_EQ(Drain(*forced).imu, 100u);
}

TEST(RosbagReader, LidarTimeOffsetShiftsScans) {
  ScratchDir dir;
  SurveySpec spec;
  WriteSurveyBag(dir / "s.bag", spec);
  config::InputOptions options;
  options.lidar_time_offset_s = 0.25;
  auto reader = OpenSurvey(dir / "s.bag", options);
  EXPECT_FALSE(AnyContains(reader->Summary().warnings, "clocks differ"));
  for (const auto& m : Drain(*reader).messages) {
    if (m.kind != LogMessage::Kind::kScan) continue;
    EXPECT_EQ(m.stamp_ns, spec.start_ns + 250'000'000);
    EXPECT_EQ(m.scan.stamp_ns, m.stamp_ns);
    break;
  }
}

TEST(RosbagReader, WarnsWhenLidarAndImuClocksDiffer) {
  ScratchDir dir;
  const std::string path = dir / "clocks.bag";
  {
    // An Ouster stamping with time since boot, an IMU on Unix time.
    testing::BagWriter w(path, BagCompression::kNone);
    const int64_t unix_ns = 1'700'000'000'000'000'000;
    for (int k = 0; k < 3; ++k) {
      const int64_t t = unix_ns + k * 100'000'000;
      w.WriteImu("/imu", t, t, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero());
      w.WriteCloud("/points", t,
                   testing::MakeSweep(PointConvention::kOuster, 3'600'000'000'000 + k * 100'000'000, 100));
    }
  }
  auto reader = OpenSurvey(path, {});
  EXPECT_TRUE(AnyContains(reader->Summary().warnings,
                          "the LiDAR and IMU clocks differ; set input.lidar_time_offset_s"));
}

TEST(RosbagReader, SeveralPointCloudTopicsNeedAChoice) {
  ScratchDir dir;
  const std::string path = dir / "two.bag";
  {
    testing::BagWriter w(path, BagCompression::kNone);
    for (int k = 0; k < 3; ++k) {
      const int64_t t = 1'000'000'000'000 + k * 100'000'000;
      w.WriteCloud("/front/points", t, testing::MakeSweep(PointConvention::kOuster, t, 100));
      w.WriteCloud("/rear/points", t, testing::MakeSweep(PointConvention::kVelodyne, t, 50));
    }
  }
  config::InputOptions options;
  options.imu_topic = "none";
  auto reader = OpenSurvey(path, options);
  EXPECT_EQ(reader->Summary().lidar_topic, "");
  EXPECT_TRUE(AnyContains(reader->Summary().warnings, "several sensor_msgs/PointCloud2 topics"));
  EXPECT_THAT(
      DrainError(path, options),
      AllOf(StartsWith(path + ": several sensor_msgs/PointCloud2 topics (/front/points, /rear/points)"),
            HasSubstr("--lidar-topic"), HasSubstr("input.lidar_topic")));
  options.lidar_topic = "/rear/points";
  auto chosen = OpenSurvey(path, options);
  const Drained d = Drain(*chosen);
  EXPECT_EQ(d.scans, 3u);
  EXPECT_EQ(d.messages.front().scan.cloud.size(), 50u);
  EXPECT_THAT(chosen->Summary().point_time_convention, StartsWith("velodyne"));
}

TEST(RosbagReader, BadTopicOverrides) {
  ScratchDir dir;
  const std::string path = dir / "s.bag";
  WriteSurveyBag(path, SurveySpec{});
  config::InputOptions options;
  options.imu_topic = "/nope";
  EXPECT_THAT(DrainError(path, options),
              AllOf(HasSubstr(path), HasSubstr("input.imu_topic = /nope: no such topic (topics: ")));
  options = {};
  options.lidar_topic = "/imu";
  EXPECT_THAT(DrainError(path, options), HasSubstr("input.lidar_topic = /imu is a sensor_msgs/Imu, not a "
                                                   "sensor_msgs/PointCloud2"));
  options = {};
  options.imu_topic = "none";
  options.gnss_topic = "none";
  auto reader = OpenSurvey(path, options);
  const Drained d = Drain(*reader);
  EXPECT_EQ(d.imu + d.gnss, 0u);
  EXPECT_EQ(d.scans, 20u);
  EXPECT_EQ(reader->Summary().imu_accel_unit, "");
}

TEST(RosbagReader, NoPointCloud2IsDescribedButCannotRun) {
  ScratchDir dir;
  const std::string path = dir / "imu_only.bag";
  SurveySpec spec;
  spec.lidar_rate_hz = 0;
  const auto counts = WriteSurveyBag(path, spec);
  auto reader = OpenSurvey(path, {});
  EXPECT_EQ(reader->Summary().lidar_topic, "");
  EXPECT_EQ(reader->Summary().imu_topic, "/imu");
  EXPECT_TRUE(AnyContains(reader->Summary().warnings, "no sensor_msgs/PointCloud2 topic"));
  LogMessage m;
  EXPECT_EQ(ErrorOf([&] { reader->Next(&m); }),
            path +
                ": no sensor_msgs/PointCloud2 topic (topics: /imu [sensor_msgs/Imu], /fix "
                "[sensor_msgs/NavSatFix])");
  config::InputOptions options;
  options.lidar_topic = "none";
  auto imu_only = OpenSurvey(path, options);
  const Drained d = Drain(*imu_only);
  EXPECT_EQ(d.imu, counts.imu);
  EXPECT_EQ(d.gnss, counts.gnss);
}

TEST(RosbagReader, BackwardsStampsThrow) {
  ScratchDir dir;
  SurveySpec spec;
  spec.backwards_scan = 5;
  WriteSurveyBag(dir / "back.bag", spec);
  EXPECT_THAT(DrainError(dir / "back.bag"), AllOf(StartsWith(dir / "back.bag" + ": /points message 6 at "),
                                                  HasSubstr("header stamp goes backwards by 0.05")));
}

TEST(RosbagReader, ImuGapThrowsUnlessTolerated) {
  ScratchDir dir;
  SurveySpec spec;
  spec.imu_gap_start_s = 1.0;
  spec.imu_gap_length_s = 0.5975;  // leaves out t = 1.000 ... 1.595 s
  WriteSurveyBag(dir / "gap.bag", spec);
  EXPECT_THAT(DrainError(dir / "gap.bag"),
              AllOf(StartsWith(dir / "gap.bag" + ": /imu message 201 at 1.600 s"),
                    HasSubstr("IMU gap of 0.605"), HasSubstr("input.max_imu_gap_s = 0.5")));
  config::InputOptions options;
  options.max_imu_gap_s = 1.0;
  EXPECT_EQ(DrainError(dir / "gap.bag", options), "");
}

TEST(RosbagReader, InvalidAndNearPointsAreDroppedAndCounted) {
  ScratchDir dir;
  SurveySpec spec;
  spec.nan_points_per_scan = 7;
  spec.near_points_per_scan = 3;
  WriteSurveyBag(dir / "nan.bag", spec);
  auto reader = OpenSurvey(dir / "nan.bag", {});
  const Drained d = Drain(*reader);
  ASSERT_EQ(d.scans, 20u);
  EXPECT_EQ(reader->Stats().dropped_invalid_points, 20u * 7);
  EXPECT_EQ(reader->Stats().dropped_near_points, 20u * 3);
  for (const auto& m : d.messages) {
    if (m.kind == LogMessage::Kind::kScan) {
      ASSERT_EQ(m.scan.cloud.size(), spec.points_per_scan - 10);
    }
  }
}

TEST(RosbagReader, EmptyScanThrowsOrIsSkipped) {
  ScratchDir dir;
  SurveySpec spec;
  spec.empty_scan = 4;
  WriteSurveyBag(dir / "empty.bag", spec);
  EXPECT_THAT(DrainError(dir / "empty.bag"),
              AllOf(StartsWith(dir / "empty.bag" + ": /points message 5 at "),
                    HasSubstr("scan has no valid points (500 points, 500 NaN/inf"),
                    HasSubstr("input.skip_empty_scans")));
  config::InputOptions options;
  options.skip_empty_scans = true;
  auto reader = OpenSurvey(dir / "empty.bag", options);
  EXPECT_EQ(Drain(*reader).scans, 19u);
  EXPECT_EQ(reader->Stats().skipped_empty_scans, 1u);
}

TEST(RosbagReader, CloudWithoutXyzThrows) {
  ScratchDir dir;
  SurveySpec spec;
  spec.no_xyz = true;
  WriteSurveyBag(dir / "abc.bag", spec);
  auto reader = OpenSurvey(dir / "abc.bag", {});  // info still works
  EXPECT_TRUE(AnyContains(reader->Summary().warnings, "no x/y/z fields"));
  EXPECT_THAT(DrainError(dir / "abc.bag"),
              AllOf(StartsWith(dir / "abc.bag" + ": /points message 1 at "),
                    HasSubstr("PointCloud2 has no x/y/z fields (fields: a, b, c, intensity, t,")));
}

TEST(RosbagReader, TruncatedBagFailsUnlessAllowed) {
  ScratchDir dir;
  SurveySpec spec;
  spec.compression = BagCompression::kBz2;
  const auto counts = WriteSurveyBag(dir / "full.bag", spec);
  const uint64_t size = std::filesystem::file_size(dir / "full.bag");
  const std::string path = dir / "cut.bag";
  testing::CopyTruncated(dir / "full.bag", path, size * 7 / 10);
  const std::string error = ErrorOf([&] { OpenSurvey(path, {}); });
  EXPECT_THAT(error,
              AllOf(StartsWith(path + ": truncated bag: readable up to byte "),
                    HasSubstr(" of " + std::to_string(size * 7 / 10) + " ("), HasSubstr(" messages in 1."),
                    HasSubstr("s); rerun with --allow-truncated to process the readable part")));
  config::InputOptions options;
  options.allow_truncated = true;
  auto reader = OpenSurvey(path, options);
  EXPECT_TRUE(reader->Stats().truncated);
  EXPECT_THAT(reader->Stats().truncation, StartsWith("truncated bag: readable up to byte "));
  EXPECT_THAT(reader->Summary().warnings, Contains(reader->Stats().truncation));
  EXPECT_EQ(reader->Summary().compression, "bz2");
  EXPECT_EQ(reader->Summary().lidar_topic, "/points");
  const Drained d = Drain(*reader);
  EXPECT_GT(d.scans, counts.scans / 2);
  EXPECT_LT(d.scans, counts.scans);
  EXPECT_GT(d.imu, counts.imu / 2);
  for (size_t i = 1; i < d.messages.size(); ++i)
    ASSERT_LE(d.messages[i - 1].stamp_ns, d.messages[i].stamp_ns);
}

// rosbag_reader_fuzz: the index's copy of the /fix connection record holds a
// header field of 31092 bytes in its 3211 bytes of data, which ros::Header::parse
// read past rosbag's buffer (heap-buffer-overflow in rosbag::Bag::open). The
// index is refused before rosbag reads it; the records themselves are whole.
TEST(RosbagReader, FuzzedIndexConnectionHeaderFieldPastItsRecord) {
  const std::string path =
      std::string(FORESTINV_SOURCE_DIR) + "/tests/io/regressions/index-connection-data-field-past-its-end.bag";
  const std::string problem = "its index unusable (malformed connection header in the index at byte 11431)";
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(path, {}); }),
              AllOf(StartsWith(path + ": truncated bag: readable up to byte 17189 of 17189 "), HasSubstr(problem)));
  config::InputOptions options;
  options.allow_truncated = true;
  auto reader = OpenSurvey(path, options);
  EXPECT_THAT(reader->Stats().truncation, HasSubstr(problem));
  const Drained d = Drain(*reader);
  EXPECT_GT(d.scans, 0u);
  EXPECT_GT(d.imu, 0u);
}

TEST(RosbagReader, NotABagMissingOrEmpty) {
  ScratchDir dir;
  testing::WriteFile(dir / "notes.bag", "hello world\nmore");
  EXPECT_EQ(ErrorOf([&] { OpenSurvey(dir / "notes.bag", {}); }),
            dir / "notes.bag" + ": not a ROS1 bag (starts with \"hello world\", expected \"#ROSBAG V2.0\")");
  testing::WriteFile(dir / "empty.bag", "");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(dir / "empty.bag", {}); }), HasSubstr(": not a ROS1 bag (empty file"));
  testing::WriteFile(dir / "old.bag", "#ROSBAG V1.2\n....");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(dir / "old.bag", {}); }),
              HasSubstr("only bag format 2.0 is supported"));
  EXPECT_EQ(ErrorOf([&] { OpenSurvey(dir / "missing.bag", {}); }), dir / "missing.bag" + ": no such file");
  EXPECT_FALSE(IsRosbag(dir / "missing.bag"));
  EXPECT_FALSE(IsRosbag(dir / "notes.bag"));
  // A directory goes to the scan-folder reader, which needs scans in it.
  std::filesystem::create_directories(dir / "empty_dir");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(dir / "empty_dir", {}); }),
              StartsWith(dir / "empty_dir" + ": not a survey log"));
}

// Real bags (robot_localization test data): IMU and GNSS only.
TEST(RosbagReaderReal, RobotLocalizationTest1) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test1.bag", path);
  EXPECT_TRUE(IsRosbag(path));
  auto reader = OpenSurvey(path, {});
  const LogSummary& s = reader->Summary();
  EXPECT_EQ(s.compression, "bz2");
  EXPECT_NEAR(s.DurationS(), 395, 5);
  EXPECT_EQ(s.size_bytes, 1470835u);
  EXPECT_EQ(s.lidar_topic, "");
  EXPECT_EQ(s.imu_topic, "/imu/data");
  EXPECT_EQ(s.gnss_topic, "/fix");
  EXPECT_TRUE(AnyContains(s.warnings, "no sensor_msgs/PointCloud2 topic"));
  EXPECT_EQ(s.imu_accel_unit, "m/s2");
  EXPECT_NEAR(s.imu_gravity_norm, 9.8, 0.3);
  for (const auto& t : s.topics) {
    if (t.name == "/imu/data") {
      EXPECT_EQ(t.type, "sensor_msgs/Imu");
      EXPECT_EQ(t.message_count, 11865u);
      EXPECT_NEAR(t.RateHz(), 30, 30 * 0.03);
    }
    if (t.name == "/fix") {
      EXPECT_EQ(t.type, "sensor_msgs/NavSatFix");
      EXPECT_EQ(t.message_count, 989u);
    }
  }
  LogMessage m;
  EXPECT_THAT(ErrorOf([&] { reader->Next(&m); }), StartsWith(path + ": no sensor_msgs/PointCloud2 topic"));

  config::InputOptions options;
  options.lidar_topic = "none";
  auto stream = OpenSurvey(path, options);
  const Drained d = Drain(*stream);
  EXPECT_EQ(d.imu, 11865u);
  EXPECT_EQ(d.gnss, 989u);
  double lat_min = 90, lat_max = -90, lon_min = 180, lon_max = -180, norm_sum = 0;
  for (const auto& msg : d.messages) {
    if (msg.kind == LogMessage::Kind::kImu) norm_sum += msg.imu.accel_m_s2.norm();
    if (msg.kind != LogMessage::Kind::kGnss || msg.gnss.status < 0) continue;
    lat_min = std::min(lat_min, msg.gnss.latitude_deg), lat_max = std::max(lat_max, msg.gnss.latitude_deg);
    lon_min = std::min(lon_min, msg.gnss.longitude_deg), lon_max = std::max(lon_max, msg.gnss.longitude_deg);
  }
  EXPECT_NEAR(norm_sum / double(d.imu), 9.8, 0.3);
  // A robot driving for 6.5 minutes: a real place, and less than ~2 km across.
  EXPECT_GT(lat_min, -90);
  EXPECT_LT(lat_max, 90);
  EXPECT_GT(std::abs(lat_min) + std::abs(lon_min), 1.0);  // not null-island zeros
  EXPECT_LT(lat_max - lat_min, 0.02);
  EXPECT_LT(lon_max - lon_min, 0.02);
  EXPECT_GT(lat_max - lat_min, 1e-6);  // it moved
  // The Husky drove near Boston (42.376 N, 71.147 W).
  EXPECT_NEAR(lat_min, 42.376, 0.05);
  EXPECT_NEAR(lon_min, -71.147, 0.05);
}

TEST(RosbagReaderReal, RobotLocalizationTest2) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test2.bag", path);
  auto reader = OpenSurvey(path, {});
  const LogSummary& s = reader->Summary();
  EXPECT_EQ(s.compression, "bz2");
  EXPECT_NEAR(s.DurationS(), 61, 2);
  EXPECT_EQ(s.imu_topic, "/imu/data");
  EXPECT_EQ(s.imu_accel_unit, "m/s2");
  EXPECT_NEAR(s.imu_gravity_norm, 9.8, 0.3);
  bool found = false;
  for (const auto& t : s.topics) {
    if (t.name != "/imu/data") continue;
    found = true;
    EXPECT_EQ(t.message_count, 3061u);
    EXPECT_NEAR(t.RateHz(), 50, 50 * 0.03);
  }
  EXPECT_TRUE(found);
}

TEST(RosbagReaderReal, TruncatedRealBagIsReadUpToTheCut) {
  std::string real;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test2.bag", real);
  ScratchDir dir;
  const uint64_t size = std::filesystem::file_size(real);
  testing::CopyTruncated(real, dir / "cut.bag", size * 8 / 10);
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(dir / "cut.bag", {}); }),
              AllOf(HasSubstr(dir / "cut.bag" + ": truncated bag: readable up to byte "),
                    HasSubstr("--allow-truncated")));
  config::InputOptions options;
  options.allow_truncated = true;
  options.lidar_topic = "none";
  auto reader = OpenSurvey(dir / "cut.bag", options);
  EXPECT_EQ(reader->Summary().compression, "bz2");
  EXPECT_EQ(reader->Summary().imu_accel_unit, "m/s2");
  const Drained d = Drain(*reader);
  EXPECT_GT(d.imu, 3061u * 6 / 10);
  EXPECT_LT(d.imu, 3061u);
  EXPECT_TRUE(reader->Stats().truncated);
}

}  // namespace
}  // namespace forestinv::io
