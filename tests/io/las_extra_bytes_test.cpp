#include "forestinv/io/las_extra_bytes.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/las_format.hpp"
#include "io/las_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using las_test::Get;
using las_test::HandMadeLas12;
using las_test::Put;
using las_test::SyntheticCloud;

TEST(Las, DecodesHandMadeExtraBytes) {
  ScratchDir dir;
  WriteFile(dir / "hand.las", HandMadeLas12());
  const PointCloud c = ReadLas(dir / "hand.las");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c.xyz[1].x(), 112.35, 1e-9);
  EXPECT_NEAR(c.xyz[1].y(), 195.0, 1e-9);
  EXPECT_NEAR(c.xyz[1].z(), 0.07, 1e-9);
  EXPECT_EQ(c.Field("return_number")[0], 2);
  EXPECT_EQ(c.Field("number_of_returns")[0], 4);
  EXPECT_EQ(c.Field("classification")[0], 5);  // flag bits masked off
  EXPECT_EQ(c.Field("gps_time")[1], 43.5);
  EXPECT_EQ(c.Field("height_cm")[0], -3.5);  // -7 × scale 0.5
  EXPECT_EQ(c.Field("height_cm")[1], -3.0);
  EXPECT_EQ(c.FindField("height_cm")->type, FieldType::kFloat64);
  EXPECT_EQ(c.Field("normal[0]")[0], 0.25);
  EXPECT_EQ(c.Field("normal[1]")[0], -1.0);
  EXPECT_EQ(c.Field("normal[2]")[1], 3.0);
  EXPECT_EQ(c.FindField("normal[2]")->type, FieldType::kFloat32);
  EXPECT_EQ(c.fields().size(), 5u + 1u + 3u);  // standard (with gps_time), height_cm, normal[0..2]
}

TEST(Las, ReadsExtraBytesDescribedInAnEvlr) {
  // LAS 1.4 allows the Extra Bytes descriptors in an extended VLR after the
  // points: move the writer's VLR there and expect the same fields back.
  ScratchDir dir;
  const PointCloud in = SyntheticCloud(false);
  WriteLas(dir / "vlr.las", in);
  const std::string b = ReadFile(dir / "vlr.las");
  const uint32_t point_offset = Get<uint32_t>(b, 96);
  const std::string vlr = b.substr(375, point_offset - 375);
  std::string moved = b.substr(0, 375) + b.substr(point_offset);
  Put<uint32_t>(moved, 96, 375);
  Put<uint32_t>(moved, 100, 0);
  Put<uint64_t>(moved, 235, moved.size());
  Put<uint32_t>(moved, 243, 1);
  std::string evlr(60, '\0');
  evlr.replace(0, 20, vlr.substr(0, 20));  // reserved, user id, record id
  Put<uint64_t>(evlr, 20, vlr.size() - 54);
  moved += evlr + vlr.substr(54);
  WriteFile(dir / "evlr.las", moved);
  const PointCloud out = ReadLas(dir / "evlr.las");
  ASSERT_EQ(out.size(), in.size());
  EXPECT_EQ(out.Field("tree_id"), in.Field("tree_id"));
  EXPECT_EQ(out.Field("height_m"), in.Field("height_m"));
  EXPECT_EQ(out.FindField("time_offset_ns")->type, FieldType::kInt32);
}

// The writer's descriptors parse back to the same fields, packed after the
// standard record in order, and decode a record written at those offsets.
TEST(Las, ExtraBytesDescriptorsRoundTrip) {
  PointCloud cloud;
  cloud.AddField("label", FieldType::kUInt8);
  cloud.AddField("tree_id", FieldType::kInt32);
  cloud.AddField("range_m", FieldType::kFloat64);
  const std::vector<const PointField*> fields = {&cloud.fields()[0], &cloud.fields()[1], &cloud.fields()[2]};
  std::string vlr(las::kVlrHeaderSize + las::kDescriptorSize * fields.size(), '\0');
  las::WriteExtraBytesVlr(fields, vlr.data());
  EXPECT_TRUE(las::IsExtraBytesRecord(vlr.data()));
  EXPECT_EQ(Get<uint16_t>(vlr, 20), 3 * 192);

  const int standard = 30, record = 30 + 1 + 4 + 8;
  const std::vector<las::ExtraField> parsed =
      las::ParseExtraBytes("x.las", vlr.data() + las::kVlrHeaderSize, vlr.size() - las::kVlrHeaderSize,
                           standard, record);
  ASSERT_EQ(parsed.size(), 3u);
  EXPECT_EQ(parsed[0].name, "label");
  EXPECT_EQ(parsed[1].name, "tree_id");
  EXPECT_EQ(parsed[2].name, "range_m");
  EXPECT_EQ(parsed[0].record_offset, 30);
  EXPECT_EQ(parsed[1].record_offset, 31);
  EXPECT_EQ(parsed[2].record_offset, 35);
  EXPECT_EQ(parsed[0].type, FieldType::kUInt8);
  EXPECT_EQ(parsed[1].type, FieldType::kInt32);
  EXPECT_EQ(parsed[2].type, FieldType::kFloat64);

  std::string r(record, '\0');
  r[30] = char(7);
  Put<int32_t>(r, 31, -42);
  Put<double>(r, 35, 12.625);
  EXPECT_EQ(las::DecodeExtra(parsed[0], r.data()), 7.0);
  EXPECT_EQ(las::DecodeExtra(parsed[1], r.data()), -42.0);
  EXPECT_EQ(las::DecodeExtra(parsed[2], r.data()), 12.625);

  try {
    las::ParseExtraBytes("x.las", vlr.data() + las::kVlrHeaderSize, vlr.size() - las::kVlrHeaderSize, standard,
                         record - 1);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "x.las: bad LAS header: Extra Bytes VLR describes 13 bytes per point but records have 12 after "
              "the standard fields");
  }
  vlr[2] = 'X';  // another user id
  EXPECT_FALSE(las::IsExtraBytesRecord(vlr.data()));
}

}  // namespace
}  // namespace forestinv::io
