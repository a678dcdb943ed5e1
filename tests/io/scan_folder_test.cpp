#include "forestinv/io/scan_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "forestinv/io/ply.hpp"
#include "io/scan_folder_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using scan_folder_test::Contains;
using scan_folder_test::kInf;
using scan_folder_test::kNaN;
using scan_folder_test::MakeKittiFolder;
using scan_folder_test::OpenError;
using scan_folder_test::Options;
using scan_folder_test::ReadAll;
using scan_folder_test::ReadError;
using scan_folder_test::WriteImu;
using scan_folder_test::WriteKitti;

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
