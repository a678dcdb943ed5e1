#include "forestinv/io/imu_csv.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "io/scan_folder_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using scan_folder_test::MakeKittiFolder;
using scan_folder_test::OpenError;
using scan_folder_test::Options;
using scan_folder_test::ReadAll;
using scan_folder_test::ReadError;
using scan_folder_test::WriteImu;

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


TEST(ImuCsv, ColumnsByNameAndLinesCounted) {
  ScratchDir dir;
  WriteFile(dir / "imu.csv", "stamp_ns, ax, ay, az, gx, gy, gz\n\n5, 1, 2, 3, 4, 5, 6\n7,0,0,9.8,0,0,x\n");
  ImuCsv csv(dir / "imu.csv");
  ImuSample s;
  ASSERT_TRUE(csv.Read(&s));
  EXPECT_EQ(csv.Where(), dir / "imu.csv" + " line 3");  // the blank line is skipped but counted
  EXPECT_EQ(s.stamp_ns, 5);
  EXPECT_EQ(s.accel_m_s2, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.gyro_rad_s, Eigen::Vector3d(4, 5, 6));
  EXPECT_FALSE(s.has_orientation);
  try {
    csv.Read(&s);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "imu.csv" + " line 4: cannot read value 'x'");
  }
  EXPECT_FALSE(csv.Read(&s));
}

}  // namespace
}  // namespace forestinv::io
