// ROS 2 bags through io::OpenSurvey: the same synthetic survey as a ROS 1 bag,
// an MCAP bag (each compression, tiny chunks, no summary, big-endian CDR,
// split files) and a sqlite3 bag reads back message for message identical;
// bare .mcap/.db3 files, truncation, undecodable topics and broken bags give
// one-line errors or counted skips.
#include "forestinv/io/ros2_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "forestinv/core/error.hpp"
#include "forestinv/io/db3_reader.hpp"
#include "forestinv/io/db3_writer.hpp"
#include "forestinv/io/mcap_compression.hpp"
#include "forestinv/io/ros2_metadata.hpp"
#include "forestinv/io/ros2_writer.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "support/bag_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::ScratchDir;
using testing::SurveySpec;

std::vector<LogMessage> Drain(const std::string& path, const config::InputOptions& options = {}) {
  auto reader = OpenSurvey(path, options);
  std::vector<LogMessage> out;
  LogMessage m;
  while (reader->Next(&m)) out.push_back(std::move(m));
  return out;
}

using ::forestinv::testing::ErrorOf;

bool AnyContains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines) {
    if (l.find(text) != std::string::npos) return true;
  }
  return false;
}

// Every message equal: kind, stamp, points and their fields, IMU and GNSS values.
void ExpectSameMessages(const std::vector<LogMessage>& a, const std::vector<LogMessage>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].kind, b[i].kind) << i;
    ASSERT_EQ(a[i].stamp_ns, b[i].stamp_ns) << i;
    if (a[i].kind == LogMessage::Kind::kScan) {
      const PointCloud& ca = a[i].scan.cloud;
      const PointCloud& cb = b[i].scan.cloud;
      ASSERT_EQ(ca.xyz, cb.xyz) << i;
      ASSERT_EQ(ca.fields().size(), cb.fields().size()) << i;
      for (size_t f = 0; f < ca.fields().size(); ++f) {
        EXPECT_EQ(ca.fields()[f].name, cb.fields()[f].name);
        EXPECT_EQ(ca.fields()[f].values, cb.fields()[f].values) << ca.fields()[f].name;
      }
      EXPECT_EQ(a[i].scan.frame_id, b[i].scan.frame_id);
      EXPECT_EQ(a[i].scan.has_point_time, b[i].scan.has_point_time);
    } else if (a[i].kind == LogMessage::Kind::kImu) {
      EXPECT_EQ(a[i].imu.accel_m_s2, b[i].imu.accel_m_s2) << i;
      EXPECT_EQ(a[i].imu.gyro_rad_s, b[i].imu.gyro_rad_s) << i;
      EXPECT_EQ(a[i].imu.has_orientation, b[i].imu.has_orientation) << i;
    } else {
      EXPECT_EQ(a[i].gnss.latitude_deg, b[i].gnss.latitude_deg) << i;
      EXPECT_EQ(a[i].gnss.longitude_deg, b[i].gnss.longitude_deg) << i;
    }
  }
}

struct Survey {
  ScratchDir dir;
  std::string bag;
  std::vector<LogMessage> truth;  // read from the ROS 1 bag
  LogSummary summary;
  explicit Survey(const SurveySpec& spec = SurveySpec()) : bag(dir / "survey.bag") {
    testing::WriteSurveyBag(bag, spec);
    truth = Drain(bag);
    summary = OpenSurvey(bag, {})->Summary();
  }
  std::string Convert(const std::string& name, const Ros2WriterOptions& options) {
    const std::string folder = dir / name;
    ConvertRosbagToRos2(bag, folder, options);
    return folder;
  }
};

Ros2WriterOptions Mcap(const std::string& compression) {
  Ros2WriterOptions o;
  o.mcap_compression = compression;
  o.mcap_chunk_size_bytes = 64 * 1024;
  return o;
}

TEST(Ros2Reader, McapWithEachCompressionReadsLikeTheRos1Bag) {
  Survey s;
  ASSERT_GT(s.truth.size(), 400u);
  for (const std::string compression : {"", "zstd", "lz4"}) {
    const std::string folder = s.Convert("mcap_" + (compression.empty() ? "none" : compression), Mcap(compression));
    SCOPED_TRACE(folder);
    ExpectSameMessages(s.truth, Drain(folder));
    const LogSummary sum = OpenSurvey(folder, {})->Summary();
    EXPECT_EQ(sum.path, folder);
    EXPECT_EQ(sum.format, "ROS2 bag (MCAP, 1 file)");
    EXPECT_EQ(sum.compression, compression.empty() ? "none" : compression);
    EXPECT_EQ(sum.lidar_topic, "/points");
    EXPECT_EQ(sum.imu_topic, "/imu");
    EXPECT_EQ(sum.gnss_topic, "/fix");
    EXPECT_EQ(sum.point_time_convention, s.summary.point_time_convention);
    EXPECT_EQ(sum.imu_accel_unit, s.summary.imu_accel_unit);
    EXPECT_EQ(sum.start_ns, s.summary.start_ns);
    EXPECT_EQ(sum.end_ns, s.summary.end_ns);
    ASSERT_EQ(sum.topics.size(), 3u);
    for (const auto& t : sum.topics) {
      EXPECT_THAT(t.type, StartsWith("sensor_msgs/msg/"));
      const auto ros1 = std::find_if(s.summary.topics.begin(), s.summary.topics.end(),
                                     [&](const TopicSummary& r) { return r.name == t.name; });
      ASSERT_NE(ros1, s.summary.topics.end());
      EXPECT_EQ(t.message_count, ros1->message_count);
    }
    EXPECT_TRUE(sum.warnings.empty()) << sum.warnings.front();
    // The file on its own reads the same.
    ExpectSameMessages(s.truth, Drain(folder + "/" + fs::path(folder).filename().string() + "_0.mcap"));
  }
}

TEST(Ros2Reader, Db3ReadsLikeTheRos1BagWithOrWithoutMetadata) {
  Survey s;
  Ros2WriterOptions o;
  o.storage = Ros2Storage::kSqlite3;
  const std::string folder = s.Convert("db3", o);
  ExpectSameMessages(s.truth, Drain(folder));
  EXPECT_EQ(OpenSurvey(folder, {})->Summary().format, "ROS2 bag (sqlite3, 1 file)");
  // No metadata.yaml: the .db3's own topics table names the types.
  fs::remove(folder + "/metadata.yaml");
  const std::string db3 = folder + "/db3_0.db3";
  ExpectSameMessages(s.truth, Drain(db3));
  ExpectSameMessages(s.truth, Drain(folder));
  EXPECT_TRUE(AnyContains(OpenSurvey(folder, {})->Summary().warnings, "no metadata.yaml"));
  EXPECT_EQ(OpenSurvey(db3, {})->Summary().lidar_topic, "/points");
}

TEST(Ros2Reader, EveryConventionBigEndianCdrAndBigEndianPoints) {
  for (auto convention : {testing::PointConvention::kVelodyne, testing::PointConvention::kLivox,
                          testing::PointConvention::kHesai}) {
    SurveySpec spec;
    spec.convention = convention;
    spec.duration_s = 0.5;
    spec.big_endian = convention == testing::PointConvention::kHesai;
    Survey s(spec);
    Ros2WriterOptions o = Mcap("zstd");
    o.big_endian_cdr = true;
    const std::string folder = s.Convert("be", o);
    ExpectSameMessages(s.truth, Drain(folder));
    EXPECT_EQ(OpenSurvey(folder, {})->Summary().point_time_convention, s.summary.point_time_convention);
  }
}

TEST(Ros2Reader, TinyChunksScansLargerThanAChunkAndSplitFiles) {
  SurveySpec spec;
  spec.points_per_scan = 2000;  // 2,000 × 48 B Ouster points: ~96 kB per scan
  Survey s(spec);
  Ros2WriterOptions o = Mcap("lz4");
  o.mcap_chunk_size_bytes = 4096;
  o.split_every_messages = 97;
  const std::string folder = s.Convert("split", o);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(folder)) files += e.path().extension() == ".mcap";
  EXPECT_GE(files, 4u);
  ExpectSameMessages(s.truth, Drain(folder));
  EXPECT_EQ(OpenSurvey(folder, {})->Summary().format, "ROS2 bag (MCAP, " + std::to_string(files) + " files)");
  // The same split as sqlite3.
  o.storage = Ros2Storage::kSqlite3;
  ExpectSameMessages(s.truth, Drain(s.Convert("split_db3", o)));
  // Without metadata.yaml the files are taken in name order (split_10 after split_9).
  fs::remove(folder + "/metadata.yaml");
  ExpectSameMessages(s.truth, Drain(folder));
}

TEST(Ros2Reader, WithoutSummaryIsReadByLinearScanAndSaysSo) {
  Survey s;
  Ros2WriterOptions o = Mcap("zstd");
  o.mcap_summary = false;
  const std::string folder = s.Convert("nosummary", o);
  ExpectSameMessages(s.truth, Drain(folder));
  const LogSummary sum = OpenSurvey(folder, {})->Summary();
  EXPECT_TRUE(AnyContains(sum.warnings, "read by linear scan (no summary section"));
}

TEST(Ros2Reader, CutShortMcapNeedsAllowTruncatedAndReadsWhatIsThere) {
  Survey s;
  const std::string folder = s.Convert("cut", Mcap("zstd"));
  const std::string file = folder + "/cut_0.mcap";
  testing::TruncateFile(file, fs::file_size(file) * 2 / 3);
  const std::string e = ErrorOf([&] { OpenSurvey(folder, {}); });
  EXPECT_THAT(e, AllOf(StartsWith(file + ": read by linear scan (no footer"), HasSubstr("--allow-truncated")));
  EXPECT_EQ(e.find('\n'), std::string::npos);
  config::InputOptions allow;
  allow.allow_truncated = true;
  auto reader = OpenSurvey(folder, allow);
  std::vector<LogMessage> got;
  LogMessage m;
  while (reader->Next(&m)) got.push_back(std::move(m));
  EXPECT_TRUE(reader->Stats().truncated);
  EXPECT_GT(got.size(), s.truth.size() / 3);
  ASSERT_LT(got.size(), s.truth.size());
  // What was read is the start of the survey. Messages near the cut can be
  // reordered by the reorder window, so compare the first half only.
  std::vector<LogMessage> head(s.truth.begin(), s.truth.begin() + long(got.size() / 2));
  got.resize(got.size() / 2);
  ExpectSameMessages(head, got);
}

TEST(Ros2Reader, UndecodableTopicsAreCountedAndSkipped) {
  Survey s;
  const std::string folder = s.dir / "livox";
  {
    Ros2BagWriter w(folder, Mcap("zstd"));
    // Livox's own message type, a TF topic and a PointCloud2 in another encoding.
    for (int i = 0; i < 7; ++i) {
      w.WriteSerialized("/livox/custom", "livox_ros_driver2/msg/CustomMsg", s.summary.start_ns + i, {0, 1, 0, 0, 1});
    }
    w.WriteSerialized("/tf", "tf2_msgs/msg/TFMessage", s.summary.start_ns, {0, 1, 0, 0});
    w.WriteSerialized("/points_json", "sensor_msgs/msg/PointCloud2", s.summary.start_ns, {'{', '}'}, "json");
    w.Close();
  }
  const LogSummary sum = OpenSurvey(folder, {})->Summary();
  EXPECT_TRUE(AnyContains(sum.warnings, "skipped 9 messages of types forestinv does not decode: "));
  EXPECT_TRUE(AnyContains(sum.warnings, "/livox/custom [livox_ros_driver2/msg/CustomMsg] 7 msgs"));
  EXPECT_TRUE(AnyContains(sum.warnings, "/points_json [sensor_msgs/msg/PointCloud2, json encoding] 1 msgs"));
  EXPECT_TRUE(AnyContains(sum.warnings, "record with xfer_format 0"));
  EXPECT_EQ(sum.lidar_topic, "");
  EXPECT_THAT(ErrorOf([&] { Drain(folder); }), StartsWith(folder + ": no sensor_msgs/msg/PointCloud2 topic"));
  // Chosen explicitly, the foreign encoding is named.
  config::InputOptions lidar_json;
  lidar_json.lidar_topic = "/points_json";
  EXPECT_THAT(ErrorOf([&] { Drain(folder, lidar_json); }), HasSubstr("is serialized as json, not cdr"));
}

TEST(Ros2Reader, CutShortMessageNamesFileTopicAndMessage) {
  Survey s;
  const std::string folder = s.dir / "short";
  {
    Ros2BagWriter w(folder, Mcap("zstd"));
    ImuSample imu;
    for (int i = 0; i < 50; ++i) {
      imu.stamp_ns = s.summary.start_ns + i * 5'000'000;
      imu.accel_m_s2 = {0, 0, 9.81};
      w.WriteImu("/imu", imu.stamp_ns, imu, 1.0, "imu");
    }
    w.WriteSerialized("/points", "sensor_msgs/msg/PointCloud2", s.summary.start_ns + 100'000'000, {0, 1, 0, 0, 7, 0});
    w.Close();
  }
  const std::string e = ErrorOf([&] { Drain(folder); });
  EXPECT_THAT(e, AllOf(StartsWith(folder + ": /points message 1"), HasSubstr("cut short")));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

// A file named .mcap or .db3 that is neither gets the ROS 2 reader's error, not
// "not a ROS1 bag" (the guess for files of any other name).
TEST(Ros2Reader, FilesNamedAsRos2BagsGetTheRos2Error) {
  ScratchDir dir;
  testing::WriteFile(dir / "survey.mcap", "not a bag at all");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(dir / "survey.mcap", {}); }),
              StartsWith(dir / "survey.mcap" + ": not an MCAP file"));
  testing::WriteFile(dir / "survey.db3", "not a bag at all");
  const std::string e = ErrorOf([&] { OpenSurvey(dir / "survey.db3", {}); });
  EXPECT_THAT(e, StartsWith(dir / "survey.db3" + ": "));
  EXPECT_THAT(e, ::testing::Not(HasSubstr("ROS1")));
}

TEST(Ros2Reader, BrokenBagsGiveOneLineErrorsNamingTheFile) {
  Survey s;
  const std::string folder = s.Convert("broken", Mcap("zstd"));
  // metadata.yaml lists a file that is not there.
  fs::rename(folder + "/broken_0.mcap", folder + "/elsewhere.mcap");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(folder, {}); }),
              StartsWith(folder + "/metadata.yaml: lists broken_0.mcap, which is missing"));
  // A .mcap that is not one.
  testing::WriteFile(folder + "/broken_0.mcap", "definitely not a bag");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(folder, {}); }), StartsWith(folder + "/broken_0.mcap: not an MCAP file"));
  // Per-file compression is named, not misread.
  testing::WriteFile(folder + "/metadata.yaml",
                     "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
                     "  compression_format: zstd\n  compression_mode: FILE\n"
                     "  relative_file_paths:\n    - elsewhere.mcap\n");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(folder, {}); }), HasSubstr("ros2 bag decompress"));
  // An empty folder is not a survey log.
  fs::create_directories(s.dir / "empty");
  EXPECT_THAT(ErrorOf([&] { OpenSurvey(s.dir / "empty", {}); }), HasSubstr("not a survey log"));
}

// rosbag2's compression_mode MESSAGE: each message a zstd frame.
TEST(Ros2Reader, PerMessageZstdIsUndone) {
  SurveySpec spec;
  spec.duration_s = 1.0;
  Survey s(spec);
  Ros2WriterOptions o;
  o.storage = Ros2Storage::kSqlite3;
  const std::string plain = s.Convert("plain", o);
  const std::string folder = s.dir / "zstd";
  fs::create_directories(folder);
  {
    Db3Reader in(plain + "/plain_0.db3");
    Db3Writer out(folder + "/zstd_0.db3");
    std::vector<int64_t> ids;
    for (const auto& t : in.topics()) {
      ids.push_back(t.id);
      EXPECT_EQ(out.AddTopic(t.name, t.type, t.serialization_format), t.id);
    }
    in.Start(ids);
    int64_t id = 0, ts = 0;
    const uint8_t* data = nullptr;
    size_t size = 0;
    while (in.Next(&id, &ts, &data, &size)) {
      const std::vector<uint8_t> z = Compress("zstd", data, size);
      out.Write(id, ts, z.data(), z.size());
    }
    out.Close();
  }
  Ros2BagMetadata meta = ReadRos2Metadata(plain + "/metadata.yaml");
  meta.relative_file_paths = {"zstd_0.db3"};
  meta.compression_format = "zstd";
  meta.compression_mode = "MESSAGE";
  WriteRos2Metadata(folder + "/metadata.yaml", meta);
  ExpectSameMessages(s.truth, Drain(folder));
  ExpectSameMessages(s.truth, Drain(folder + "/zstd_0.db3"));  // the folder's metadata.yaml still applies
  EXPECT_EQ(OpenSurvey(folder, {})->Summary().compression, "zstd (per message)");
}

TEST(Ros2Reader, ImuInGIsDetected) {
  SurveySpec spec;
  spec.imu_in_g = true;
  spec.duration_s = 1.0;
  Survey s(spec);
  const std::string folder = s.Convert("g", Mcap("zstd"));
  EXPECT_EQ(OpenSurvey(folder, {})->Summary().imu_accel_unit, "g");
  ExpectSameMessages(s.truth, Drain(folder));
}

}  // namespace
}  // namespace forestinv::io
