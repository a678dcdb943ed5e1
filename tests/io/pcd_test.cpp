#include "forestinv/io/pcd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;

template <class T>
void Append(std::string& bytes, T v) {
  bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
}

PointCloud FieldZoo() {
  PointCloud c;
  for (int i = 0; i < 2000; ++i) c.xyz.emplace_back(0.01 * i, 5.0 - 0.5 * i, std::cos(i));
  auto& u8 = c.AddField("label", FieldType::kUInt8);
  auto& i8 = c.AddField("i8", FieldType::kInt8);
  auto& u16 = c.AddField("ring", FieldType::kUInt16);
  auto& i16 = c.AddField("i16", FieldType::kInt16);
  auto& u32 = c.AddField("u32", FieldType::kUInt32);
  auto& i32 = c.AddField("time_offset_ns", FieldType::kInt32);
  auto& f32 = c.AddField("intensity", FieldType::kFloat32);
  auto& f64 = c.AddField("gps_time", FieldType::kFloat64);
  for (size_t i = 0; i < c.size(); ++i) {
    u8[i] = double(i % 256);
    i8[i] = double(int(i % 256) - 128);
    u16[i] = double(i * 30);
    i16[i] = -double(i * 16);
    u32[i] = double(i) * 2e6;
    i32[i] = -5e7 + double(i) * 5e4;
    f32[i] = double(float(i / 9.0));
    f64[i] = 1.7e9 + double(i) / 7;
  }
  return c;
}

TEST(Pcd, BinaryRoundTripKeepsEveryFieldAndType) {
  ScratchDir dir;
  const PointCloud in = FieldZoo();
  WritePcd(dir / "rt.pcd", in);
  const std::string text = ReadFile(dir / "rt.pcd");
  EXPECT_NE(text.find("SIZE 4 4 4 1 1 2 2 4 4 4 8\nTYPE F F F U I U I U I F F\n"), std::string::npos);
  const PointCloud out = ReadPcd(dir / "rt.pcd");
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) ASSERT_EQ(out.xyz[i], in.xyz[i].cast<float>().cast<double>()) << i;
  ASSERT_EQ(out.fields().size(), in.fields().size());
  for (size_t f = 0; f < in.fields().size(); ++f) {
    EXPECT_EQ(out.fields()[f].name, in.fields()[f].name);
    EXPECT_EQ(out.fields()[f].type, in.fields()[f].type) << in.fields()[f].name;
    EXPECT_EQ(out.fields()[f].values, in.fields()[f].values) << in.fields()[f].name;
  }
}

TEST(Pcd, GeoreferencedCoordinatesAreWrittenAsDoubles) {
  PointCloud c;
  c.xyz = {Eigen::Vector3d(612345.678, 5112345.25, 230.125), Eigen::Vector3d(612346.001, 5112340.5, 231)};
  ScratchDir dir;
  WritePcd(dir / "geo.pcd", c);
  EXPECT_NE(ReadFile(dir / "geo.pcd").find("SIZE 8 8 8\nTYPE F F F\n"), std::string::npos);
  const PointCloud out = ReadPcd(dir / "geo.pcd");
  EXPECT_EQ(out.xyz, c.xyz);
}

TEST(Pcd, ColourIsPackedAsPclRgbAndUnpackedOnRead) {
  PointCloud c;
  c.xyz = {Eigen::Vector3d(1, 2, 3)};
  c.AddField("red", FieldType::kUInt8, 10);
  c.AddField("green", FieldType::kUInt8, 200);
  c.AddField("blue", FieldType::kUInt8, 255);
  c.AddField("label", FieldType::kUInt8, 4);
  ScratchDir dir;
  WritePcd(dir / "rgb.pcd", c);
  const std::string b = ReadFile(dir / "rgb.pcd");
  EXPECT_NE(b.find("FIELDS x y z label rgb\n"), std::string::npos);
  uint32_t packed;
  std::memcpy(&packed, b.data() + b.size() - 4, 4);
  EXPECT_EQ(packed, 0xFF0AC8FFu);  // alpha 255, then red, green, blue
  const PointCloud out = ReadPcd(dir / "rgb.pcd");
  EXPECT_EQ(out.Field("red")[0], 10);
  EXPECT_EQ(out.Field("green")[0], 200);
  EXPECT_EQ(out.Field("blue")[0], 255);
  EXPECT_EQ(out.Field("label")[0], 4);
  EXPECT_EQ(out.FindField("red")->type, FieldType::kUInt8);
}

TEST(Pcd, ReadsOrganizedAsciiWithNanArraysAndPadding) {
  ScratchDir dir;
  WriteFile(dir / "org.pcd",
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z normal _ rgba\n"
            "SIZE 4 4 4 4 1 4\nTYPE F F F F U U\nCOUNT 1 1 1 3 1 1\nWIDTH 2\nHEIGHT 2\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
            "1 2 3 0 0 1 0 4278255360\n"
            "nan nan nan 0 0 0 0 0\n"
            "4 5 6 0.5 0.25 -1 0 16909060\n"
            "7 8 9 1 1 1 0 0\n");
  const PointCloud c = ReadPcd(dir / "org.pcd");
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(std::isnan(c.xyz[1].x()));  // kept: filtering is the caller's choice
  EXPECT_EQ(c.xyz[2], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.Field("normal[0]")[2], 0.5);
  EXPECT_EQ(c.Field("normal[2]")[2], -1.0);
  EXPECT_FALSE(c.HasField("_"));
  EXPECT_EQ(c.Field("green")[0], 255);  // 0xFF00FF00
  EXPECT_EQ(c.Field("alpha")[0], 255);
  EXPECT_EQ(c.Field("red")[0], 0);
  EXPECT_EQ(c.Field("alpha")[2], 1);  // 0x01020304
  EXPECT_EQ(c.Field("red")[2], 2);
  EXPECT_EQ(c.Field("green")[2], 3);
  EXPECT_EQ(c.Field("blue")[2], 4);
}

TEST(Pcd, ReadsBinaryCompressedThroughPcl) {
  // PCL's binary_compressed: sizes, then LZF data of the fields one after the
  // other (all x, then all y, ...). Encoded here as LZF literal runs only
  // (a control byte n < 32 followed by n + 1 bytes), which is valid LZF.
  const int n = 5;
  std::string columns;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < n; ++i) Append<float>(columns, float(10 * axis + i));
  }
  for (int i = 0; i < n; ++i) Append<uint16_t>(columns, uint16_t(100 + i));
  std::string lzf;
  for (size_t at = 0; at < columns.size(); at += 32) {
    const size_t run = std::min<size_t>(32, columns.size() - at);
    lzf += char(run - 1);
    lzf += columns.substr(at, run);
  }
  std::string file =
      "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 5\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA binary_compressed\n";
  Append<uint32_t>(file, uint32_t(lzf.size()));
  Append<uint32_t>(file, uint32_t(columns.size()));
  file += lzf;
  ScratchDir dir;
  WriteFile(dir / "c.pcd", file);
  const PointCloud c = ReadPcd(dir / "c.pcd");
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c.xyz[3], Eigen::Vector3d(3, 13, 23));
  EXPECT_EQ(c.Field("ring"), (std::vector<double>{100, 101, 102, 103, 104}));
  EXPECT_EQ(c.FindField("ring")->type, FieldType::kUInt16);
}

TEST(Pcd, ReportsUnreadableFiles) {
  ScratchDir dir;
  try {
    ReadPcd(dir / "absent.pcd");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "absent.pcd" + ": no such file");
  }
  WriteFile(dir / "junk.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nDATA binary\n");
  EXPECT_THROW(ReadPcd(dir / "junk.pcd"), Error);
  WriteFile(dir / "noxyz.pcd", "VERSION 0.7\nFIELDS a\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1\n");
  try {
    ReadPcd(dir / "noxyz.pcd");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "noxyz.pcd" + ": PCD file lacks an x, y or z field");
  }
  PointCloud bad;
  bad.xyz = {Eigen::Vector3d::Zero()};
  bad.AddField("two words", FieldType::kUInt8);
  EXPECT_THROW(WritePcd(dir / "bad.pcd", bad), Error);
}

}  // namespace
}  // namespace forestinv::io
