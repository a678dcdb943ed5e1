#include "forestinv/io/pointcloud2_decode.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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

void ExpectGeometry(const PointCloud2DecodeResult& r, const SyntheticCloud& truth) {
  ASSERT_EQ(r.scan.cloud.size(), truth.size());
  for (size_t i = 0; i < truth.size(); i += 37) {
    EXPECT_NEAR(r.scan.cloud.xyz[i].x(), truth.values[0][i], 1e-5);
    EXPECT_NEAR(r.scan.cloud.xyz[i].y(), truth.values[1][i], 1e-5);
    EXPECT_NEAR(r.scan.cloud.xyz[i].z(), truth.values[2][i], 1e-5);
  }
}

TEST(PointCloud2Decode, VelodyneFloatSecondsRelative) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kVelodyne, kStamp, 1000);
  const auto r = Decode(cloud);
  ExpectGeometry(r, cloud);
  ExpectOffsets(r, cloud, 10.0);  // float32 seconds: ~7 ns resolution at 0.1 s
  EXPECT_EQ(r.time.description, "velodyne: field time float32, seconds relative to the header stamp");
  EXPECT_TRUE(r.time.warning.empty());
  EXPECT_EQ(r.scan.cloud.Field(fields::kRing)[17], 1.0);
  EXPECT_EQ(r.scan.cloud.Field(fields::kIntensity)[300], 300 % 256);
  EXPECT_EQ(r.scan.stamp_ns, kStamp);
  EXPECT_EQ(r.scan.frame_id, "lidar");
}

TEST(PointCloud2Decode, OusterUint32NanosecondsRelative) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 1024);
  const auto r = Decode(cloud);
  ExpectGeometry(r, cloud);
  ExpectOffsets(r, cloud, 1e-6);  // integer nanoseconds: exact up to the truth's own rounding
  EXPECT_EQ(r.time.description, "ouster: field t uint32, nanoseconds relative to the header stamp");
  EXPECT_EQ(r.scan.cloud.Field("reflectivity")[5], 42.0);
  EXPECT_EQ(r.scan.cloud.FindField(fields::kRing)->type, FieldType::kUInt16);
  EXPECT_EQ(r.scan.cloud.Field(fields::kRing)[31], 15.0);
}

TEST(PointCloud2Decode, LivoxFloat64AbsoluteNanoseconds) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kLivox, kStamp, 2000);
  const auto r = Decode(cloud);
  ExpectGeometry(r, cloud);
  ExpectOffsets(r, cloud, 300.0);  // a float64 holds 1.7e18 ns to 256 ns
  EXPECT_EQ(r.time.convention, "livox");
  EXPECT_EQ(r.time.reference, PointTimeLayout::Reference::kAbsolute);
  EXPECT_THAT(r.time.description, HasSubstr("absolute nanoseconds"));
  EXPECT_EQ(r.scan.cloud.Field(fields::kRing)[7], 3.0);  // line → ring
  EXPECT_EQ(r.scan.cloud.Field(fields::kTag)[7], 16.0);
}

TEST(PointCloud2Decode, HesaiFloat64AbsoluteSeconds) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kHesai, kStamp, 1000);
  const auto r = Decode(cloud);
  ExpectGeometry(r, cloud);
  ExpectOffsets(r, cloud, 500.0);  // a float64 holds 1.7e9 s to 0.24 µs
  EXPECT_EQ(r.time.description,
            "hesai: field timestamp float64, absolute seconds on the header stamp's clock");
}

TEST(PointCloud2Decode, BigEndianMatchesLittleEndian) {
  for (const auto convention : {PointConvention::kOuster, PointConvention::kLivox}) {
    SyntheticCloud cloud = MakeSweep(convention, kStamp, 500);
    const auto little = Decode(cloud);
    cloud.big_endian = true;
    const auto big = Decode(cloud);
    ExpectGeometry(big, cloud);
    ExpectOffsets(big, cloud, 300.0);
    EXPECT_EQ(big.scan.cloud.xyz, little.scan.cloud.xyz);
    EXPECT_EQ(big.scan.cloud.Field(fields::kRing), little.scan.cloud.Field(fields::kRing));
    EXPECT_EQ(big.scan.cloud.Field(fields::kTimeOffsetNs), little.scan.cloud.Field(fields::kTimeOffsetNs));
  }
}

TEST(PointCloud2Decode, OrganizedCloudWithRowPaddingAndDoubleXyz) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 64 * 16);
  cloud.height = 16;
  cloud.row_padding_bytes = 12;
  cloud.datatypes[0] = cloud.datatypes[1] = cloud.datatypes[2] = kPfFloat64;
  cloud.Values("x")[100] = 1234567.125;  // a UTM-sized value float32 would round
  const auto r = Decode(cloud);
  ExpectGeometry(r, cloud);
  ExpectOffsets(r, cloud, 1e-6);
  EXPECT_EQ(r.scan.cloud.xyz[100].x(), 1234567.125);
}

TEST(PointCloud2Decode, DropsAndCountsInvalidAndNearPoints) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kVelodyne, kStamp, 100);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cloud.Values("x")[3] = nan;
  cloud.Values("z")[4] = std::numeric_limits<double>::infinity();
  cloud.Values("time")[5] = nan;
  for (const char* axis : {"x", "y", "z"}) cloud.Values(axis)[6] = 0.0;  // an Ouster no-return
  cloud.Values("x")[7] = 0.2, cloud.Values("y")[7] = 0.0, cloud.Values("z")[7] = 0.0;
  PointCloud2DecodeOptions options;
  options.min_range_m = 0.3;
  const auto r = Decode(cloud, options);
  EXPECT_EQ(r.scan.dropped_invalid, 3u);
  EXPECT_EQ(r.dropped_near, 2u);
  EXPECT_EQ(r.scan.cloud.size(), 95u);
  r.scan.cloud.CheckConsistent();
  // The kept points keep their own time: point 8 is now the 4th.
  EXPECT_NEAR(r.scan.cloud.Field(fields::kTimeOffsetNs)[3], cloud.sweep_time_s[8] * 1e9, 10.0);
}

TEST(PointCloud2Decode, MissingXyzThrows) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 10);
  cloud.names[2] = "height";
  try {
    Decode(cloud);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(kWhere));
    EXPECT_THAT(e.what(), HasSubstr("no x/y/z fields (fields: x, y, height, intensity, t"));
  }
}

TEST(PointCloud2Decode, LayoutThatDoesNotFitTheDataThrows) {
  const SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 10);
  std::vector<uint8_t> storage;
  RawPointCloud2 raw = cloud.Pack(&storage);
  raw.data_size -= 1;
  EXPECT_THROW(
      {
        try {
          DecodePointCloud2(raw, {}, kWhere);
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("data has"));
          throw;
        }
      },
      Error);
  raw = cloud.Pack(&storage);
  raw.fields[0].offset = raw.point_step - 2;
  EXPECT_THROW(DecodePointCloud2(raw, {}, kWhere), Error);
  raw = cloud.Pack(&storage);
  raw.fields[1].datatype = 9;
  EXPECT_THROW(DecodePointCloud2(raw, {}, kWhere), Error);
}

TEST(PointCloud2Decode, EmptyCloudDecodesToNoPoints) {
  SyntheticCloud cloud = MakeSweep(PointConvention::kOuster, kStamp, 0);
  const auto r = Decode(cloud);
  EXPECT_TRUE(r.scan.cloud.empty());
  EXPECT_FALSE(r.scan.has_point_time);
}

}  // namespace
}  // namespace forestinv::io
