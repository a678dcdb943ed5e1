#include "forestinv/io/pointcloud2_encode.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr int64_t kStampNs = 1'700'000'000'123'456'789;

using ::forestinv::testing::ErrorOf;

// n points 2-30 m away with values that use every bit of a float, offsets
// spanning ~0.1 s that are not multiples of anything, rings 0-63 and tags.
ScanPoints MakeScan(size_t n, int64_t stamp_ns = kStampNs) {
  ScanPoints s;
  s.stamp_ns = stamp_ns;
  s.frame_id = "lidar";
  for (size_t i = 0; i < n; ++i) {
    const double azimuth = 0.0157 * double(i);
    const double range = 2.0 + 28.0 * double((i * 7919) % 1000) / 1000.0;
    s.xyz_m.emplace_back(float(range * std::cos(azimuth)), float(range * std::sin(azimuth)),
                         float(0.37 * std::sin(0.11 * double(i)) - 1.3));
    s.intensity.push_back(float(i % 256) + 0.25f);
    s.time_offset_ns.push_back(int64_t(i) * 250'000 + int64_t((i * 7919) % 1000));
    s.ring.push_back(uint16_t(i % 64));
    s.tag.push_back(uint8_t((i % 3) * 0x10));
  }
  return s;
}

template <typename T>
T Read(const EncodedCloud& c, size_t point, uint32_t offset) {
  T v;
  std::memcpy(&v, c.data.data() + point * c.layout.point_step + offset, sizeof(T));
  return v;
}

using FieldRow = std::tuple<std::string, uint32_t, uint8_t>;

std::vector<FieldRow> Rows(const RawPointCloud2& c) {
  std::vector<FieldRow> rows;
  for (const auto& f : c.fields) {
    EXPECT_EQ(f.count, 1u) << f.name;
    rows.emplace_back(f.name, f.offset, f.datatype);
  }
  return rows;
}

// The layouts as the drivers' own sources define them.
TEST(PointCloud2Encode, LivoxLayoutIsLivoxRosDriver2PackedPoint) {
  const EncodedCloud c = EncodeScan(MakeScan(3), DriverLayout::kLivoxRos2Driver);
  EXPECT_EQ(c.layout.point_step, 26u);
  EXPECT_EQ(Rows(c.layout), (std::vector<FieldRow>{{"x", 0, kPfFloat32},
                                                   {"y", 4, kPfFloat32},
                                                   {"z", 8, kPfFloat32},
                                                   {"intensity", 12, kPfFloat32},
                                                   {"tag", 16, kPfUInt8},
                                                   {"line", 17, kPfUInt8},
                                                   {"timestamp", 18, kPfFloat64}}));
}

TEST(PointCloud2Encode, VelodyneLayoutIsPointcloudXyzirtModifierLayout) {
  const EncodedCloud c = EncodeScan(MakeScan(3), DriverLayout::kVelodyne);
  EXPECT_EQ(c.layout.point_step, 22u);
  EXPECT_EQ(Rows(c.layout), (std::vector<FieldRow>{{"x", 0, kPfFloat32},
                                                   {"y", 4, kPfFloat32},
                                                   {"z", 8, kPfFloat32},
                                                   {"intensity", 12, kPfFloat32},
                                                   {"ring", 16, kPfUInt16},
                                                   {"time", 18, kPfFloat32}}));
}

TEST(PointCloud2Encode, OusterLayoutIsOusterRosPointWithPclPadding) {
  const EncodedCloud c = EncodeScan(MakeScan(3), DriverLayout::kOuster);
  EXPECT_EQ(c.layout.point_step, 48u);
  EXPECT_EQ(Rows(c.layout), (std::vector<FieldRow>{{"x", 0, kPfFloat32},
                                                   {"y", 4, kPfFloat32},
                                                   {"z", 8, kPfFloat32},
                                                   {"intensity", 16, kPfFloat32},
                                                   {"t", 20, kPfUInt32},
                                                   {"reflectivity", 24, kPfUInt16},
                                                   {"ring", 26, kPfUInt16},
                                                   {"ambient", 28, kPfUInt16},
                                                   {"range", 32, kPfUInt32}}));
}

TEST(PointCloud2Encode, HesaiLayoutIsPointXyzitWithPclPadding) {
  const EncodedCloud c = EncodeScan(MakeScan(3), DriverLayout::kHesai);
  EXPECT_EQ(c.layout.point_step, 48u);
  EXPECT_EQ(Rows(c.layout), (std::vector<FieldRow>{{"x", 0, kPfFloat32},
                                                   {"y", 4, kPfFloat32},
                                                   {"z", 8, kPfFloat32},
                                                   {"intensity", 16, kPfFloat32},
                                                   {"timestamp", 24, kPfFloat64},
                                                   {"ring", 32, kPfUInt16}}));
}

TEST(PointCloud2Encode, StoresEachValueAtItsOffsetAndZeroesThePadding) {
  const ScanPoints s = MakeScan(50);
  const EncodedCloud c = EncodeScan(s, DriverLayout::kOuster);
  ASSERT_EQ(c.layout.height, 1u);
  ASSERT_EQ(c.layout.width, 50u);
  EXPECT_EQ(c.layout.row_step, 50u * 48u);
  EXPECT_EQ(c.data.size(), 50u * 48u);
  EXPECT_FALSE(c.layout.is_bigendian);  // the test hosts are little-endian
  EXPECT_EQ(c.layout.stamp_ns, kStampNs);
  EXPECT_EQ(c.layout.frame_id, "lidar");
  for (size_t i = 0; i < s.xyz_m.size(); ++i) {
    EXPECT_EQ(Read<float>(c, i, 0), s.xyz_m[i].x());
    EXPECT_EQ(Read<float>(c, i, 4), s.xyz_m[i].y());
    EXPECT_EQ(Read<float>(c, i, 8), s.xyz_m[i].z());
    EXPECT_EQ(Read<float>(c, i, 16), s.intensity[i]);
    EXPECT_EQ(Read<uint32_t>(c, i, 20), uint32_t(s.time_offset_ns[i]));
    EXPECT_EQ(Read<uint16_t>(c, i, 24), uint16_t(i % 256));  // reflectivity: rounded intensity
    EXPECT_EQ(Read<uint16_t>(c, i, 26), s.ring[i]);
    EXPECT_EQ(Read<uint16_t>(c, i, 28), 0u);
    EXPECT_EQ(Read<uint32_t>(c, i, 32), uint32_t(std::lround(s.xyz_m[i].norm() * 1000.0)));
    for (const uint32_t pad : {12u, 13u, 14u, 15u, 30u, 31u, 36u, 40u, 47u}) {
      EXPECT_EQ(c.data[i * 48 + pad], 0u) << "padding byte " << pad;
    }
  }
}

TEST(PointCloud2Encode, AbsoluteTimesRoundOnceFromIntegerNanoseconds) {
  const ScanPoints s = MakeScan(20);
  const EncodedCloud livox = EncodeScan(s, DriverLayout::kLivoxRos2Driver);
  const EncodedCloud hesai = EncodeScan(s, DriverLayout::kHesai);
  for (size_t i = 0; i < s.xyz_m.size(); ++i) {
    const int64_t abs_ns = s.stamp_ns + s.time_offset_ns[i];
    EXPECT_EQ(Read<double>(livox, i, 18), double(abs_ns));
    EXPECT_EQ(Read<uint8_t>(livox, i, 16), s.tag[i]);
    EXPECT_EQ(Read<uint8_t>(livox, i, 17), s.ring[i]);
    // The nearest double to abs_ns / 1e9, computed without a wide rounding
    // of abs_ns first: within half an ulp of the exact seconds.
    const double seconds = Read<double>(hesai, i, 24);
    const long double exact = static_cast<long double>(abs_ns) / 1e9L;
    const double half_ulp = (std::nextafter(seconds, 1e300) - seconds) / 2;
    EXPECT_LE(std::abs(static_cast<long double>(seconds) - exact), half_ulp * 1.0000001L) << i;
  }
}

TEST(PointCloud2Encode, OptionalFieldsDefaultToZero) {
  ScanPoints s;
  s.stamp_ns = kStampNs;
  s.xyz_m = {{1, 2, 3}, {4, 5, 6}};
  const EncodedCloud c = EncodeScan(s, DriverLayout::kVelodyne);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(Read<float>(c, i, 12), 0.0f);
    EXPECT_EQ(Read<uint16_t>(c, i, 16), 0u);
    EXPECT_EQ(Read<float>(c, i, 18), 0.0f);
  }
  EXPECT_EQ(Read<float>(c, 1, 8), 6.0f);
}

TEST(PointCloud2Encode, EmptyScanKeepsTheLayout) {
  ScanPoints s;
  s.stamp_ns = kStampNs;
  const EncodedCloud c = EncodeScan(s, DriverLayout::kHesai);
  EXPECT_EQ(c.layout.width, 0u);
  EXPECT_EQ(c.layout.height, 1u);
  EXPECT_EQ(c.layout.point_step, 48u);
  EXPECT_EQ(c.layout.fields.size(), 6u);
  EXPECT_TRUE(c.data.empty());
}

TEST(PointCloud2Encode, DenseOnlyWithoutNanPoints) {
  ScanPoints s = MakeScan(10);
  EXPECT_TRUE(EncodeScan(s, DriverLayout::kOuster).is_dense);
  s.xyz_m[4] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const EncodedCloud c = EncodeScan(s, DriverLayout::kOuster);
  EXPECT_FALSE(c.is_dense);
  EXPECT_TRUE(std::isnan(Read<float>(c, 4, 0)));
  EXPECT_EQ(Read<uint32_t>(c, 4, 32), 0u);  // no range for no return
}

TEST(PointCloud2Encode, ViewPointsIntoTheOwnedBytes) {
  const EncodedCloud c = EncodeScan(MakeScan(7), DriverLayout::kVelodyne);
  const RawPointCloud2 v = c.View();
  EXPECT_EQ(v.data, c.data.data());
  EXPECT_EQ(v.data_size, c.data.size());
  EXPECT_EQ(v.point_step, c.layout.point_step);
  EXPECT_EQ(v.fields.size(), c.layout.fields.size());
}

// Through the project's own decoder: each layout is recognised as its driver
// and every value comes back within what the layout stores.
class EncodeDecode : public ::testing::TestWithParam<DriverLayout> {};

TEST_P(EncodeDecode, DecoderRecognisesTheDriverAndRecoversEveryPoint) {
  const DriverLayout layout = GetParam();
  const ScanPoints s = MakeScan(400);
  const EncodedCloud c = EncodeScan(s, layout);
  const PointCloud2DecodeResult r = DecodePointCloud2(c.View(), {}, "test");
  EXPECT_THAT(r.time.description, StartsWith(std::string(DriverLayoutName(layout)) + ":"));
  EXPECT_TRUE(r.time.present);
  EXPECT_TRUE(r.time.warning.empty()) << r.time.warning;
  ASSERT_EQ(r.scan.cloud.size(), s.xyz_m.size());
  EXPECT_TRUE(r.scan.has_point_time);
  const auto& t = r.scan.cloud.Field(fields::kTimeOffsetNs);
  const auto& ring = r.scan.cloud.Field(fields::kRing);
  const auto& intensity = r.scan.cloud.Field(fields::kIntensity);
  for (size_t i = 0; i < s.xyz_m.size(); ++i) {
    ASSERT_EQ(r.scan.cloud.xyz[i], s.xyz_m[i].cast<double>()) << i;
    EXPECT_EQ(intensity[i], double(s.intensity[i]));
    EXPECT_EQ(ring[i], double(s.ring[i]));
    // Coarse here (the bag test holds each layout to its storage precision):
    // a wrong unit or reference would be off by milliseconds or more.
    EXPECT_NEAR(t[i], double(s.time_offset_ns[i]), 1000.0) << i;
  }
  EXPECT_EQ(r.scan.cloud.HasField(fields::kTag), layout == DriverLayout::kLivoxRos2Driver);
}

INSTANTIATE_TEST_SUITE_P(Layouts, EncodeDecode,
                         ::testing::Values(DriverLayout::kLivoxRos2Driver, DriverLayout::kVelodyne,
                                           DriverLayout::kOuster, DriverLayout::kHesai),
                         [](const ::testing::TestParamInfo<DriverLayout>& layout) {
                           return std::string(DriverLayoutName(layout.param));
                         });

TEST(PointCloud2Encode, ParsesEveryLayoutNameAndRejectsOthers) {
  for (const DriverLayout l : {DriverLayout::kLivoxRos2Driver, DriverLayout::kVelodyne, DriverLayout::kOuster,
                               DriverLayout::kHesai}) {
    EXPECT_EQ(ParseDriverLayout(DriverLayoutName(l)), l);
  }
  EXPECT_STREQ(DriverLayoutName(DriverLayout::kLivoxRos2Driver), "livox");
  EXPECT_THAT(ErrorOf([] { ParseDriverLayout("robosense"); }),
              AllOf(HasSubstr("\"robosense\""), HasSubstr("livox, velodyne, ouster or hesai")));
  EXPECT_THAT(ErrorOf([] { ParseDriverLayout("Ouster"); }), HasSubstr("\"Ouster\""));
}

TEST(PointCloud2Encode, RejectsVectorsOfTheWrongLength) {
  ScanPoints s = MakeScan(10);
  s.ring.pop_back();
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kVelodyne); }),
              AllOf(HasSubstr("velodyne"), HasSubstr("ring has 9 values for 10 points")));
  s = MakeScan(10);
  s.time_offset_ns.push_back(0);
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kOuster); }),
              HasSubstr("time_offset_ns has 11 values for 10 points"));
}

TEST(PointCloud2Encode, RejectsTimesTheLayoutCannotHold) {
  ScanPoints s = MakeScan(10);
  s.time_offset_ns[3] = -5;
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kHesai); }),
              AllOf(HasSubstr("point 3"), HasSubstr("time_offset_ns -5")));
  s = MakeScan(10);
  s.time_offset_ns[2] = int64_t(std::numeric_limits<uint32_t>::max()) + 1;  // 4.29 s
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kOuster); }), HasSubstr("point 2"));
  EXPECT_NO_THROW(EncodeScan(s, DriverLayout::kVelodyne));
  s.time_offset_ns[2] = s.stamp_ns;  // an absolute time passed as an offset
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kLivoxRos2Driver); }), HasSubstr("point 2"));
}

TEST(PointCloud2Encode, RejectsRingsBeyondLivoxLine) {
  ScanPoints s = MakeScan(10);
  s.ring[5] = 256;
  EXPECT_THAT(ErrorOf([&] { EncodeScan(s, DriverLayout::kLivoxRos2Driver); }),
              AllOf(HasSubstr("point 5"), HasSubstr("ring 256")));
  const EncodedCloud c = EncodeScan(s, DriverLayout::kHesai);
  EXPECT_EQ(Read<uint16_t>(c, 5, 32), 256u);
}

TEST(PointCloud2Encode, LabelCloudLayoutAndValues) {
  LabelPoints l;
  l.stamp_ns = kStampNs;
  l.frame_id = "lidar";
  l.xyz_m = {{1.5f, -2.25f, 0.125f}, {10, 20, 30}, {-7, 0, 3}};
  l.label = {3, 0, 255};
  l.tree_id = {17, -1, 2'000'000'000};
  const EncodedCloud c = EncodeLabels(l);
  EXPECT_EQ(c.layout.point_step, 20u);
  EXPECT_EQ(c.layout.width, 3u);
  EXPECT_EQ(c.layout.stamp_ns, kStampNs);
  EXPECT_EQ(Rows(c.layout), (std::vector<FieldRow>{{"x", 0, kPfFloat32},
                                                   {"y", 4, kPfFloat32},
                                                   {"z", 8, kPfFloat32},
                                                   {"label", 12, kPfUInt8},
                                                   {"tree_id", 16, kPfInt32}}));
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(Read<float>(c, i, 0), l.xyz_m[i].x());
    EXPECT_EQ(Read<float>(c, i, 4), l.xyz_m[i].y());
    EXPECT_EQ(Read<float>(c, i, 8), l.xyz_m[i].z());
    EXPECT_EQ(Read<uint8_t>(c, i, 12), l.label[i]);
    EXPECT_EQ(Read<int32_t>(c, i, 16), l.tree_id[i]);
    for (const uint32_t pad : {13u, 14u, 15u}) EXPECT_EQ(c.data[i * 20 + pad], 0u);
  }
  // The decoder reads its xyz like any cloud.
  const PointCloud2DecodeResult r = DecodePointCloud2(c.View(), {}, "labels");
  ASSERT_EQ(r.scan.cloud.size(), 3u);
  EXPECT_EQ(r.scan.cloud.xyz[1], Eigen::Vector3d(10, 20, 30));
}

TEST(PointCloud2Encode, LabelCloudNeedsOneLabelAndTreeIdPerPoint) {
  LabelPoints l;
  l.xyz_m = {{1, 2, 3}, {4, 5, 6}};
  l.label = {1, 2};
  EXPECT_THAT(ErrorOf([&] { EncodeLabels(l); }),
              AllOf(HasSubstr("truth label"), HasSubstr("tree_id has 0 values for 2 points")));
  l.tree_id = {1, 2};
  l.label = {1};
  EXPECT_THAT(ErrorOf([&] { EncodeLabels(l); }), HasSubstr("label has 1 values for 2 points"));
}

}  // namespace
}  // namespace forestinv::io
