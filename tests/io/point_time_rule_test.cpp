#include "forestinv/io/point_time_rule.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "forestinv/core/log_messages.hpp"
#include "io/scan_folder_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ScratchDir;
using scan_folder_test::Contains;
using scan_folder_test::MakeTimedPcdFolder;
using scan_folder_test::Options;
using scan_folder_test::ReadAll;
using scan_folder_test::ReadError;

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


TEST(PointTimeRule, ChosenOnceAndAppliedToEachScan) {
  PointCloud first;
  first.xyz.resize(3);
  first.AddField("t", FieldType::kUInt32) = {0, 1000, 2000};
  const PointTimeRule rule = ChoosePointTime(first, "auto", 5'000'000'000, "a.pcd");
  EXPECT_EQ(rule.field, "t");
  EXPECT_EQ(rule.ns_per_unit, 1);
  EXPECT_FALSE(rule.absolute);
  EXPECT_EQ(rule.description, "field t uint32, nanoseconds relative to the scan stamp");
  ApplyPointTime(rule, 5'000'000'000, "a.pcd", &first);
  EXPECT_FALSE(first.HasField("t"));
  EXPECT_EQ(first.Field(fields::kTimeOffsetNs), (std::vector<double>{0, 1000, 2000}));

  // Absolute seconds on the stamps' clock: offsets from each scan's own stamp.
  PointCloud absolute;
  absolute.xyz.resize(2);
  absolute.AddField("timestamp", FieldType::kFloat64) = {100.0, 100.5};
  const PointTimeRule hesai = ChoosePointTime(absolute, "hesai", 100'000'000'000, "b.pcd");
  EXPECT_TRUE(hesai.absolute);
  EXPECT_FALSE(hesai.from_first_point);
  ApplyPointTime(hesai, 100'250'000'000, "b.pcd", &absolute);
  EXPECT_EQ(absolute.Field(fields::kTimeOffsetNs), (std::vector<double>{-250'000'000, 250'000'000}));

  PointCloud none;
  none.xyz.resize(1);
  EXPECT_TRUE(ChoosePointTime(none, "auto", 0, "c.pcd").field.empty());
  try {
    ApplyPointTime(rule, 0, "c.pcd", &none);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "c.pcd: no field 't', which the first scan had");
  }
}

}  // namespace
}  // namespace forestinv::io
