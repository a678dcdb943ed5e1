#include "forestinv/io/las.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"
#include "io/las_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using las_test::Get;
using las_test::SyntheticCloud;

TEST(Las, RoundTripKeepsEveryField) {
  ScratchDir dir;
  const PointCloud in = SyntheticCloud(true);
  WriteLas(dir / "rt.las", in);
  LasHeader header;
  const PointCloud out = ReadLas(dir / "rt.las", &header);
  EXPECT_EQ(header.point_format, 7);
  EXPECT_EQ(header.extra_fields,
            (std::vector<std::string>{"label", "tree_id", "height_m", "ring", "time_offset_ns", "range_m"}));
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    ASSERT_LE((out.xyz[i] - in.xyz[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << i;
  }
  for (const PointField& f : in.fields()) {
    const PointField* g = out.FindField(f.name);
    ASSERT_NE(g, nullptr) << f.name;
    EXPECT_EQ(g->values, f.values) << f.name;
  }
  for (const char* extra : {"label", "tree_id", "height_m", "ring", "time_offset_ns", "range_m"}) {
    EXPECT_EQ(out.FindField(extra)->type, in.FindField(extra)->type) << extra;
  }
  // Colour is all or nothing in LAS: the channels the cloud lacked come back as 0.
  EXPECT_EQ(out.Field("green"), std::vector<double>(in.size(), 0.0));
}

TEST(Las, WriterLaysOutLas14Format6) {
  ScratchDir dir;
  const PointCloud in = SyntheticCloud(false);
  WriteLas(dir / "f6.las", in);
  const std::string b = ReadFile(dir / "f6.las");
  EXPECT_EQ(b.substr(0, 4), "LASF");
  EXPECT_EQ(b[24], 1);
  EXPECT_EQ(b[25], 4);
  EXPECT_EQ(Get<uint16_t>(b, 94), 375);
  EXPECT_EQ(b[104], 6);
  const int extra_bytes = 1 + 4 + 4 + 2 + 4 + 8;
  EXPECT_EQ(Get<uint16_t>(b, 105), 30 + extra_bytes);
  EXPECT_EQ(Get<uint32_t>(b, 107), 0u);  // legacy count must be 0 for format 6
  EXPECT_EQ(Get<uint64_t>(b, 247), 500u);
  EXPECT_EQ(Get<double>(b, 131), 0.001);
  EXPECT_EQ(Get<double>(b, 155), 612345.0);  // offset: floor of the minimum
  EXPECT_EQ(Get<double>(b, 163), 5112342.0);
  EXPECT_EQ(Get<uint64_t>(b, 255), 167u);  // points with return number 1: i % 3 == 0
  // The Extra Bytes VLR right after the header.
  EXPECT_EQ(b.substr(375 + 2, 9), "LASF_Spec");
  EXPECT_EQ(Get<uint16_t>(b, 375 + 18), 4);
  EXPECT_EQ(b[375 + 54 + 2], 1);             // label: uchar
  EXPECT_EQ(b[375 + 54 + 192 + 2], 6);       // tree_id: long
  EXPECT_EQ(b.substr(375 + 54 + 192 + 4, 7), "tree_id");
  // The second record, field by field at the format-6 offsets.
  const size_t r = Get<uint32_t>(b, 96) + size_t(30 + extra_bytes);
  EXPECT_EQ(Get<int32_t>(b, r), 678 + 13);       // (612345.691 - 612345) / 0.001
  EXPECT_EQ(Get<uint16_t>(b, r + 12), 131);      // intensity
  EXPECT_EQ(uint8_t(b[r + 14]), 2 | (3 << 4));   // return 2 of 3
  EXPECT_EQ(b[r + 16], 1);                       // classification
  EXPECT_EQ(Get<double>(b, r + 22), 1.7e9 + 1e-5);
  EXPECT_EQ(b[r + 30], 1);                       // label, first extra byte
  EXPECT_EQ(Get<int32_t>(b, r + 31), 0);         // tree_id of point 1
}

TEST(Las, EmptyCloudRoundTrips) {
  ScratchDir dir;
  WriteLas(dir / "empty.las", PointCloud());
  LasHeader header;
  EXPECT_EQ(ReadLas(dir / "empty.las", &header).size(), 0u);
  EXPECT_EQ(header.point_count, 0u);
}

TEST(Las, WriterRejectsWhatLasCannotStore) {
  ScratchDir dir;
  PointCloud far;
  far.xyz = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3e6, 0, 0)};
  EXPECT_THROW(WriteLas(dir / "far.las", far), Error);
  PointCloud nan;
  nan.xyz = {Eigen::Vector3d(0, std::nan(""), 0)};
  EXPECT_THROW(WriteLas(dir / "nan.las", nan), Error);
  PointCloud long_name;
  long_name.xyz = {Eigen::Vector3d(1, 2, 3)};
  long_name.AddField(std::string(33, 'a'), FieldType::kUInt8);
  EXPECT_THROW(WriteLas(dir / "name.las", long_name), Error);
}

}  // namespace
}  // namespace forestinv::io
