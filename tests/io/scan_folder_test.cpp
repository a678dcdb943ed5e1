#include "forestinv/io/scan_folder.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using Point4 = std::array<float, 4>;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

void WriteKitti(const std::string& path, const std::vector<Point4>& points) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(points.data()), std::streamsize(points.size() * sizeof(Point4)));
}

config::InputOptions Options() {
  config::InputOptions o;
  o.min_range_m = 0.3;
  return o;
}

std::vector<LogMessage> ReadAll(SurveyReader& reader) {
  std::vector<LogMessage> all;
  LogMessage m;
  while (reader.Next(&m)) all.push_back(m);
  return all;
}

std::string OpenError(const std::string& path, const config::InputOptions& options = Options()) {
  try {
    OpenScanFolder(path, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string ReadError(const std::string& path, const config::InputOptions& options = Options()) {
  try {
    auto reader = OpenScanFolder(path, options);
    ReadAll(*reader);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Three KITTI scans written out of name order, stamps in KITTI's own notation.
void MakeKittiFolder(const ScratchDir& dir) {
  WriteKitti(dir / "000002.bin", {{3, 0, 0, 0.3f}});
  WriteKitti(dir / "000000.bin", {{1.5f, -2.25f, 0.5f, 0.75f}, {10, 0, 0, 0.0f}});
  WriteKitti(dir / "000001.bin", {{0, 2, 0, 0.5f}});
  WriteFile(dir / "times.txt", "0.000000e+00\n1.000000e-01\n2.000000e-01\n");
}

TEST(ScanFolder, KittiScansComeInNameOrderWithTheirStamps) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  EXPECT_TRUE(IsScanFolder(dir.path().string()));
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const LogSummary& s = reader->Summary();
  EXPECT_EQ(s.format, "scan folder (KITTI .bin)");
  ASSERT_EQ(s.topics.size(), 1u);
  EXPECT_EQ(s.topics[0].message_count, 3u);
  EXPECT_DOUBLE_EQ(s.DurationS(), 0.2);
  ASSERT_EQ(s.point_fields.size(), 4u);
  EXPECT_EQ(s.point_fields[3].name, "intensity");
  EXPECT_EQ(s.point_fields[3].type, "float32");
  EXPECT_TRUE(Contains(s.warnings.at(0), "NO PER-POINT TIME"));
  EXPECT_TRUE(Contains(s.warnings.at(1), "no imu.csv"));

  const std::vector<LogMessage> all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].stamp_ns, 0);
  EXPECT_EQ(all[1].stamp_ns, 100'000'000);
  EXPECT_EQ(all[2].scan.stamp_ns, 200'000'000);
  ASSERT_EQ(all[0].scan.cloud.size(), 2u);
  EXPECT_EQ(all[0].scan.cloud.xyz[0], Eigen::Vector3d(1.5, -2.25, 0.5));
  EXPECT_EQ(all[0].scan.cloud.Field("intensity")[0], 0.75);
  EXPECT_EQ(all[1].scan.cloud.xyz[0], Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(all[2].scan.cloud.xyz[0], Eigen::Vector3d(3, 0, 0));
  EXPECT_FALSE(all[0].scan.has_point_time);
  EXPECT_EQ(reader->Stats().scans, 3u);
}

TEST(ScanFolder, KittiLayoutWithAVelodyneSubfolder) {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "velodyne");
  WriteKitti(dir / "velodyne/000000.bin", {{1, 1, 1, 0}});
  WriteKitti(dir / "velodyne/000001.bin", {{2, 2, 2, 0}});
  WriteFile(dir / "times.txt", "5.5\n5.6\n");
  EXPECT_TRUE(IsScanFolder(dir.path().string()));
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].stamp_ns, 5'600'000'000);
  EXPECT_EQ(all[1].scan.cloud.xyz[0], Eigen::Vector3d(2, 2, 2));
}

TEST(ScanFolder, DropsAndCountsInvalidAndNearPoints) {
  ScratchDir dir;
  WriteKitti(dir / "a.bin", {{0.1f, 0.1f, 0, 1}, {kNaN, 0, 0, 2}, {0, kInf, 0, 3}, {5, 0, 0, 4}, {0, 0.35f, 0, 5}});
  WriteKitti(dir / "b.bin", {{0, 0, 0.2f, 6}, {1, 1, 1, 7}});
  WriteFile(dir / "times.txt", "1\n2\n");
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  ASSERT_EQ(all[0].scan.cloud.size(), 2u);
  EXPECT_EQ(all[0].scan.cloud.Field("intensity"), (std::vector<double>{4, 5}));
  EXPECT_EQ(all[0].scan.dropped_invalid, 2u);
  EXPECT_EQ(all[1].scan.cloud.Field("intensity"), (std::vector<double>{7}));
  EXPECT_EQ(reader->Stats().dropped_invalid_points, 2u);
  EXPECT_EQ(reader->Stats().dropped_near_points, 2u);
  EXPECT_EQ(all[1].stamp_ns, 2'000'000'000);
}

TEST(ScanFolder, EmptyScanIsAnErrorUnlessSkipped) {
  ScratchDir dir;
  WriteKitti(dir / "0.bin", {{1, 0, 0, 1}});
  WriteKitti(dir / "1.bin", {{0.1f, 0, 0, 1}, {kNaN, kNaN, kNaN, 0}});
  WriteKitti(dir / "2.bin", {});
  WriteKitti(dir / "3.bin", {{0, 0, 9, 2}});
  WriteFile(dir / "times.txt", "0\n0.1\n0.2\n0.3\n");
  const std::string e = ReadError(dir.path().string());
  EXPECT_EQ(e, dir / "1.bin" + ": scan has no valid points (2 points, 1 NaN/inf, 1 closer than input.min_range_m); "
                                "set input.skip_empty_scans to skip such scans");
  config::InputOptions skip = Options();
  skip.skip_empty_scans = true;
  auto reader = OpenScanFolder(dir.path().string(), skip);
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].stamp_ns, 300'000'000);
  EXPECT_EQ(reader->Stats().skipped_empty_scans, 2u);
  EXPECT_EQ(reader->Stats().scans, 2u);
}

TEST(ScanFolder, StampErrorsNameTheFileAndLine) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  WriteFile(dir / "times.txt", "0.0\n\n0.2\n0.1\n");
  EXPECT_EQ(ReadError(dir.path().string()),
            dir / "times.txt" + " line 4: scan 000002.bin at 0.100000000 s is before the previous scan at "
                                "0.200000000 s (timestamps going backwards)");
  WriteFile(dir / "times.txt", "0.0\n0.1\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "times.txt" + ": 2 stamps for 3 scans");
  WriteFile(dir / "times.txt", "0.0\n0.1\nabc\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "times.txt" + " line 3: cannot read stamp 'abc'");
  WriteFile(dir / "times.txt", "0.0\n000001.bin 0.1\n0.2\n");
  EXPECT_TRUE(Contains(OpenError(dir.path().string()), "times.txt line 2: expected one stamp"));
}

TEST(ScanFolder, TwoColumnStampsAreMatchedByName) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  std::filesystem::remove(dir / "times.txt");
  WriteFile(dir / "timestamps.txt",
            "000002.bin 1650000000300000000\n000000 1650000000.100000001\n000001.bin 1650000000.2\n");
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].stamp_ns, 1'650'000'000'100'000'001);  // exact: not through a double
  EXPECT_EQ(all[1].stamp_ns, 1'650'000'000'200'000'000);
  EXPECT_EQ(all[2].stamp_ns, 1'650'000'000'300'000'000);

  WriteFile(dir / "timestamps.txt", "000000.bin 1\n000001.bin 2\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "timestamps.txt" + ": no stamp for scan 000002.bin");
  WriteFile(dir / "timestamps.txt", "000000.bin 1\n000001.bin 2\n000002.bin 3\n000003.bin 4\n");
  EXPECT_EQ(OpenError(dir.path().string()),
            dir / "timestamps.txt" + " line 4: no scan named '000003.bin' in " + dir.path().string());
}

TEST(ScanFolder, NamesAreStampsOnlyWhenTheyLookLikeStamps) {
  ScratchDir dir;
  WriteKitti(dir / "1650000000.250.bin", {{1, 0, 0, 0}});
  WriteKitti(dir / "1650000000.350.bin", {{2, 0, 0, 0}});
  auto reader = OpenScanFolder(dir.path().string(), Options());
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].stamp_ns, 1'650'000'000'350'000'000);

  ScratchDir kitti;
  WriteKitti(kitti / "000000.bin", {{1, 0, 0, 0}});
  EXPECT_EQ(OpenError(kitti.path().string()),
            kitti.path().string() + ": no times.txt or timestamps.txt, and the scan names are not stamps (000000.bin)");
}

void WriteImu(const ScratchDir& dir, const std::string& text) { WriteFile(dir / "imu.csv", text); }

TEST(ScanFolder, ImuAndScansAreMergedInTimeOrder) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  std::string csv = "stamp_ns, gx, gy, gz, ax, ay, az\n";
  for (int k = 0; k <= 5; ++k) {
    csv += std::to_string(k * 50'000'000) + ",0.01,-0.02," + std::to_string(0.1 * k) + ",0.5,0.25,9.81\n";
  }
  WriteImu(dir, csv);
  auto reader = OpenScanFolder(dir.path().string(), Options());
  EXPECT_EQ(reader->Summary().imu_topic, "imu");
  EXPECT_EQ(reader->Summary().imu_accel_unit, "m/s2");
  EXPECT_DOUBLE_EQ(reader->Summary().DurationS(), 0.25);
  const auto all = ReadAll(*reader);
  std::string order;
  for (const auto& m : all) order += m.kind == LogMessage::Kind::kImu ? "i" : "S";
  EXPECT_EQ(order, "iSiiSiiSi");  // an IMU sample comes before a scan with the same stamp
  EXPECT_EQ(all[3].imu.stamp_ns, 100'000'000);
  EXPECT_EQ(all[3].imu.gyro_rad_s, Eigen::Vector3d(0.01, -0.02, 0.2));
  EXPECT_EQ(all[3].imu.accel_m_s2, Eigen::Vector3d(0.5, 0.25, 9.81));
  EXPECT_EQ(reader->Stats().imu_samples, 6u);

  config::InputOptions shifted = Options();
  shifted.lidar_time_offset_s = 0.06;  // scans at 60, 160, 260 ms on the IMU clock
  auto later = OpenScanFolder(dir.path().string(), shifted);
  order.clear();
  int64_t first_scan_ns = -1;
  for (const auto& m : ReadAll(*later)) {
    order += m.kind == LogMessage::Kind::kImu ? "i" : "S";
    if (m.kind == LogMessage::Kind::kScan && first_scan_ns < 0) first_scan_ns = m.stamp_ns;
  }
  EXPECT_EQ(order, "iiSiiSiiS");
  EXPECT_EQ(first_scan_ns, 60'000'000);

  config::InputOptions lidar_only = Options();
  lidar_only.imu_topic = "none";
  EXPECT_EQ(ReadAll(*OpenScanFolder(dir.path().string(), lidar_only)).size(), 3u);
}

TEST(ScanFolder, ImuInGWithSecondStampsAndOrientation) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  WriteImu(dir, "stamp_s,qx,qy,qz,qw,gx,gy,gz,ax,ay,az\n"
                "0.05,0,0,0.6,0.8,0,0,0,0,0,1.0\n"
                "0.15,0,0,0,1,0,0,0,0.1,0,0.99\n");
  auto reader = OpenScanFolder(dir.path().string(), Options());
  EXPECT_EQ(reader->Summary().imu_accel_unit, "g");
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 5u);
  ASSERT_EQ(all[1].kind, LogMessage::Kind::kImu);
  EXPECT_EQ(all[1].stamp_ns, 50'000'000);
  EXPECT_DOUBLE_EQ(all[1].imu.accel_m_s2.z(), 9.80665);
  EXPECT_TRUE(all[1].imu.has_orientation);
  EXPECT_EQ(all[1].imu.orientation_xyzw, Eigen::Vector4d(0, 0, 0.6, 0.8));
  EXPECT_DOUBLE_EQ(all[3].imu.accel_m_s2.x(), 0.980665);
}

TEST(ScanFolder, ImuErrorsNameTheLine) {
  ScratchDir dir;
  MakeKittiFolder(dir);
  const std::string header = "stamp_ns,gx,gy,gz,ax,ay,az\n";
  WriteImu(dir, header + "0,0,0,0,0,0,9.8\n100000000,0,0,0,0,0,9.8\n700000000,0,0,0,0,0,9.8\n");
  EXPECT_EQ(ReadError(dir.path().string()),
            dir / "imu.csv" + " line 4: IMU gap of 0.600000000 s exceeds input.max_imu_gap_s = 0.500000");
  WriteImu(dir, header + "0,0,0,0,0,0,9.8\n100000000,0,0,0,0,0,9.8\n90000000,0,0,0,0,0,9.8\n");
  EXPECT_EQ(ReadError(dir.path().string()),
            dir / "imu.csv" + " line 4: IMU stamp goes backwards by 0.010000000 s");
  WriteImu(dir, "stamp_ns,gx,gy,gz,ax,ay\n");
  EXPECT_EQ(OpenError(dir.path().string()),
            dir / "imu.csv" + " line 1: missing column 'az' (expected stamp_ns or stamp_s, gx, gy, gz, ax, ay, az)");
  WriteImu(dir, header + "0,0,0,0,0,0,9.8\n1,0,0,0,0,9.8\n");
  EXPECT_EQ(OpenError(dir.path().string()), dir / "imu.csv" + " line 3: expected 7 values, found 6");
}

// A PCD scan folder whose scans carry per-point time in `field`.
void MakeTimedPcdFolder(const ScratchDir& dir, const char* field, FieldType type,
                        const std::vector<double>& times, const std::string& stamps) {
  for (int s = 0; s < 2; ++s) {
    PointCloud c;
    c.xyz = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 2, 0), Eigen::Vector3d(0, 0, 3)};
    c.AddField("intensity", FieldType::kFloat32, 10 + s);
    c.AddField(field, type) = times;
    WritePcd(dir / ("scan" + std::to_string(s) + ".pcd"), c);
  }
  WriteFile(dir / "times.txt", stamps);
}

struct TimeCase {
  const char* field;
  FieldType type;
  std::vector<double> values;
  std::string stamps;
  std::vector<double> expected_ns;  // of the first scan
  const char* convention_part;
};

class ScanFolderPointTime : public ::testing::TestWithParam<TimeCase> {};

TEST_P(ScanFolderPointTime, BecomesOffsetsFromTheScanStamp) {
  const TimeCase& c = GetParam();
  ScratchDir dir;
  MakeTimedPcdFolder(dir, c.field, c.type, c.values, c.stamps);
  auto reader = OpenScanFolder(dir.path().string(), Options());
  EXPECT_EQ(reader->Summary().format, "scan folder (.pcd)");
  EXPECT_TRUE(Contains(reader->Summary().point_time_convention, c.convention_part))
      << reader->Summary().point_time_convention;
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  const Scan& scan = all[0].scan;
  EXPECT_TRUE(scan.has_point_time);
  const auto& offsets = scan.cloud.Field(fields::kTimeOffsetNs);
  ASSERT_EQ(offsets.size(), 3u);
  // Absolute stamps in float64 resolve ~240 ns at 1.65e9 s (and 256 ns at 1.6e18 ns).
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(offsets[i], c.expected_ns[i], 500) << i;
  EXPECT_TRUE(c.field == std::string(fields::kTimeOffsetNs) || !scan.cloud.HasField(c.field));
  EXPECT_EQ(scan.cloud.Field("intensity")[0], 10);
  EXPECT_EQ(all[1].scan.cloud.Field("intensity")[0], 11);
}

INSTANTIATE_TEST_SUITE_P(
    Conventions, ScanFolderPointTime,
    ::testing::Values(
        TimeCase{"time", FieldType::kFloat32, {-0.05, 0.0, 0.025}, "10\n10.1\n",
                 {double(-0.05f) * 1e9, 0, double(0.025f) * 1e9}, "field time float32, seconds relative"},
        TimeCase{"t", FieldType::kUInt32, {0, 1000, 99'999'999}, "10\n10.1\n", {0, 1000, 99'999'999},
                 "field t uint32, nanoseconds relative"},
        TimeCase{"timestamp", FieldType::kFloat64, {1650000000.0, 1650000000.05, 1650000000.099},
                 "1650000000\n1650000000.1\n", {0, 5e7, 9.9e7}, "field timestamp float64, seconds (absolute)"},
        TimeCase{"timestamp", FieldType::kFloat64, {1.6e18 + 1e6, 1.6e18 + 2e6, 1.6e18}, "0\n0.1\n",
                 {1e6, 2e6, 0}, "on another clock"},
        TimeCase{"time_offset_ns", FieldType::kFloat64, {-5, 0, 5}, "1\n2\n", {-5, 0, 5},
                 "field time_offset_ns"}));

TEST(ScanFolder, ForcedPointTimeNeedsItsField) {
  ScratchDir dir;
  MakeTimedPcdFolder(dir, "time", FieldType::kFloat32, {0, 0.01, 0.02}, "1\n2\n");
  config::InputOptions ouster = Options();
  ouster.point_time = "ouster";
  const std::string expected = dir / "scan0.pcd" +
                               ": input.point_time = ouster needs field 't', which the scan lacks "
                               "(fields: intensity, time)";
  EXPECT_EQ(ReadError(dir.path().string(), ouster), expected);
  EXPECT_EQ(OpenScanFolder(dir.path().string(), ouster)->Summary().warnings.at(0), expected);
  config::InputOptions none = Options();
  none.point_time = "none";
  const auto all = ReadAll(*OpenScanFolder(dir.path().string(), none));
  EXPECT_FALSE(all[0].scan.has_point_time);
  EXPECT_FALSE(all[0].scan.cloud.HasField(fields::kTimeOffsetNs));
}

TEST(ScanFolder, PlyScansAndFolderErrors) {
  ScratchDir dir;
  PointCloud c;
  c.xyz = {Eigen::Vector3d(4, 5, 6)};
  c.AddField("ring", FieldType::kUInt16, 7);
  WritePly(dir / "a.ply", c);
  WritePly(dir / "b.ply", c);
  WriteFile(dir / "times.txt", "1\n2\n");
  auto reader = OpenScanFolder(dir.path().string(), Options());
  EXPECT_EQ(reader->Summary().format, "scan folder (.ply)");
  const auto all = ReadAll(*reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].scan.cloud.Field("ring")[0], 7);

  WriteKitti(dir / "c.bin", {{1, 1, 1, 1}});
  EXPECT_EQ(OpenError(dir.path().string()),
            dir.path().string() + ": mixed scan kinds (a.ply and c.bin); keep one kind per folder");

  ScratchDir empty;
  WriteFile(empty / "notes.txt", "nothing here");
  EXPECT_FALSE(IsScanFolder(empty.path().string()));
  EXPECT_FALSE(IsScanFolder(empty / "notes.txt"));
  EXPECT_EQ(OpenError(empty.path().string()),
            empty.path().string() + ": not a scan folder (no .bin, .pcd or .ply files)");
  EXPECT_EQ(OpenError(empty / "absent"), empty / "absent" + ": no such file");

  ScratchDir odd;
  WriteFile(odd / "0.bin", std::string(20, '\0'));
  WriteFile(odd / "times.txt", "0\n");
  EXPECT_EQ(ReadError(odd.path().string()),
            odd / "0.bin" + ": size 20 is not a multiple of 16 bytes (KITTI float32 x, y, z, intensity)");
}

}  // namespace
}  // namespace forestinv::io
