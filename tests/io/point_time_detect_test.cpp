#include "forestinv/io/point_time_detect.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "forestinv/core/error.hpp"
#include "io/pointcloud2_fixtures.hpp"
#include "support/bag_writer.hpp"

namespace forestinv::io {
namespace {

using ::testing::HasSubstr;
using pointcloud2_test::Decode;
using pointcloud2_test::ExpectOffsets;
using pointcloud2_test::kStamp;
using pointcloud2_test::kWhere;
using testing::MakeSweep;
using testing::PointConvention;
using testing::SyntheticCloud;

TEST(PointCloud2Decode, NoPointTime) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kNoTime, kStamp, 100);
  const auto r = Decode(cloud);
  EXPECT_FALSE(r.scan.has_point_time);
  EXPECT_FALSE(r.time.present);
  EXPECT_FALSE(r.scan.cloud.HasField(fields::kTimeOffsetNs));
  EXPECT_EQ(r.time.description, "none: no per-point time field (fields: x, y, z, intensity)");
  EXPECT_EQ(r.scan.cloud.size(), 100u);
}

// The name says seconds (Velodyne), the values span 1e8: nanoseconds.
TEST(PointCloud2Decode, VelodyneNamedTimeHoldingNanoseconds) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kVelodyne, kStamp, 1000);
  cloud.datatypes.back() = kPfFloat64;
  for (double& t : cloud.Values("time")) t *= 1e9;
  const auto r = Decode(cloud);
  ExpectOffsets(r, cloud, 1e-3);
  EXPECT_DOUBLE_EQ(r.time.seconds_per_unit, 1e-9);
  EXPECT_EQ(r.time.reference, PointTimeLayout::Reference::kRelative);
  EXPECT_THAT(r.time.description, HasSubstr("nanoseconds relative to the header stamp"));
  EXPECT_THAT(r.time.description, HasSubstr("from the values, not the name"));
}

// `timestamp` without line/tag suggests Hesai absolute seconds; small values are relative.
TEST(PointCloud2Decode, TimestampHoldingRelativeSeconds) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kHesai, kStamp, 1000);
  cloud.Values("timestamp") = cloud.sweep_time_s;
  const auto r = Decode(cloud);
  ExpectOffsets(r, cloud, 1e-3);
  EXPECT_DOUBLE_EQ(r.time.seconds_per_unit, 1.0);
  EXPECT_EQ(r.time.reference, PointTimeLayout::Reference::kRelative);
}

// Livox-looking fields (line, tag) but `timestamp` in absolute seconds (~1.7e9).
TEST(PointCloud2Decode, LivoxFieldsWithAbsoluteSeconds) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kLivox, kStamp, 1000);
  for (size_t i = 0; i < cloud.size(); ++i)
    cloud.Values("timestamp")[i] = kStamp * 1e-9 + cloud.sweep_time_s[i];
  const auto r = Decode(cloud);
  ExpectOffsets(r, cloud, 500.0);
  EXPECT_DOUBLE_EQ(r.time.seconds_per_unit, 1.0);
  EXPECT_EQ(r.time.reference, PointTimeLayout::Reference::kAbsolute);
  EXPECT_THAT(r.time.description, HasSubstr("livox: field timestamp float64, absolute seconds"));
}

// Absolute nanoseconds since the sensor booted, while the header is in Unix time.
TEST(PointCloud2Decode, SensorClockFallsBackToEarliestPoint) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kLivox, kStamp, 1000);
  for (size_t i = 0; i < cloud.size(); ++i)
    cloud.Values("timestamp")[i] = 3.6e12 + cloud.sweep_time_s[i] * 1e9;
  const auto r = Decode(cloud);
  ExpectOffsets(r, cloud, 0.01);  // 3.6e12 in a float64: 0.5e-3 ns resolution
  EXPECT_EQ(r.time.reference, PointTimeLayout::Reference::kSensorClock);
  EXPECT_THAT(r.time.warning, HasSubstr("not on the header stamp's clock"));
}

TEST(PointCloud2Decode, ConstantTimeFieldIsIgnoredWithWarning) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 100);
  for (double& t : cloud.Values("t")) t = 0;
  const auto r = Decode(cloud);
  EXPECT_FALSE(r.scan.has_point_time);
  EXPECT_THAT(r.time.warning, HasSubstr("field t does not look like per-point time"));
}

TEST(PointCloud2Decode, EarlierLayoutIsReused) {
  const SyntheticCloud first = MakeSweep(PointConvention::kOuster, kStamp, 100);
  PointCloud2DecodeOptions options;
  options.time_layout = Decode(first).time;
  SyntheticCloud second = MakeSweep(PointConvention::kOuster, kStamp, 100);
  for (double& t : second.Values("t")) t = 5;  // would not be detectable on its own
  const auto r = Decode(second, options);
  ASSERT_TRUE(r.scan.has_point_time);
  EXPECT_EQ(r.scan.cloud.Field(fields::kTimeOffsetNs)[50], 5.0);
}

TEST(PointCloud2Decode, ForcedConventionWins) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kVelodyne, kStamp, 1000);
  for (double& t : cloud.Values("time")) t *= 1e9;  // stored in ns, unlike Velodyne
  PointCloud2DecodeOptions options;
  options.point_time = "velodyne";
  const auto r = Decode(cloud, options);
  EXPECT_DOUBLE_EQ(r.time.seconds_per_unit, 1.0);
  EXPECT_THAT(r.time.description, HasSubstr("forced by input.point_time"));
  EXPECT_THAT(r.time.warning, HasSubstr("look like velodyne: field time float32, nanoseconds"));
}

TEST(PointCloud2Decode, ForcedConventionMissingFieldThrows) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 10);
  PointCloud2DecodeOptions options;
  options.point_time = "velodyne";
  try {
    Decode(cloud, options);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(kWhere));
    EXPECT_THAT(e.what(), HasSubstr("no field 'time'"));
  }
}

TEST(PointCloud2Decode, PointTimeNoneIgnoresTime) {
  PointCloud2DecodeOptions options;
  options.point_time = "none";
  const auto r = Decode(MakeSweep(PointConvention::kOuster, kStamp, 10), options);
  EXPECT_FALSE(r.scan.has_point_time);
  EXPECT_FALSE(r.scan.cloud.HasField(fields::kTimeOffsetNs));
  EXPECT_TRUE(r.time.warning.empty());
}


// The unit on its own: which field is read per point, and how its values are taken.
TEST(PointTimeDetect, CandidateFieldAndLayoutFromTheValues) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 100);
  std::vector<uint8_t> storage;
  const RawPointCloud2 raw = cloud.Pack(&storage);
  PointCloud2DecodeOptions options;
  const RawPointField* t = FindPointTimeField(raw, options);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->name, "t");
  options.point_time = "velodyne";
  EXPECT_EQ(FindPointTimeField(raw, options), nullptr);  // no `time` field to read
  options.point_time = "none";
  EXPECT_EQ(FindPointTimeField(raw, options), nullptr);

  options.point_time = "auto";
  std::vector<double> values;
  for (const double s : cloud.sweep_time_s) values.push_back(std::round(s * 1e9));
  const PointTimeLayout layout = ChooseTimeLayout(raw, options, values, kWhere);
  EXPECT_TRUE(layout.present);
  EXPECT_EQ(layout.convention, "ouster");
  EXPECT_EQ(layout.field, "t");
  EXPECT_EQ(layout.datatype, kPfUInt32);
  EXPECT_DOUBLE_EQ(layout.seconds_per_unit, 1e-9);
  EXPECT_EQ(layout.reference, PointTimeLayout::Reference::kRelative);
  EXPECT_EQ(layout.description, "ouster: field t uint32, nanoseconds relative to the header stamp");

  options.point_time = "foo";
  try {
    ChooseTimeLayout(raw, options, values, kWhere);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), std::string(kWhere) + ": unknown input.point_time 'foo'");
  }
}

}  // namespace
}  // namespace forestinv::io
