#include "forestinv/io/ply.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;

// Appends `v` to `bytes` most significant byte first.
template <class T>
void AppendBigEndian(std::string& bytes, T v) {
  char raw[sizeof(T)];
  std::memcpy(raw, &v, sizeof v);
  for (size_t b = sizeof(T); b-- > 0;) bytes += raw[b];
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadPly(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Ply, ReadsRealCloudCompareScans) {
  std::string source, target;
  FORESTINV_REQUIRE_SHARED("registration/source.ply", source);
  FORESTINV_REQUIRE_SHARED("registration/target.ply", target);
  const PointCloud s = ReadPly(source);
  ASSERT_EQ(s.size(), 69792u);
  ASSERT_EQ(s.fields().size(), 1u);
  EXPECT_EQ(s.fields()[0].name, "intensity");  // "scalar_intensity" with CloudCompare's prefix dropped
  EXPECT_EQ(s.fields()[0].type, FieldType::kFloat32);
  // Values decoded independently with Python's struct module.
  EXPECT_EQ(s.xyz[0].x(), double(0.004045109264552593f));
  EXPECT_EQ(s.xyz[0].y(), double(2.5751945972442627f));
  EXPECT_EQ(s.xyz[0].z(), double(-1.5272173881530762f));
  EXPECT_EQ(s.Field("intensity")[0], 70.0);
  EXPECT_EQ(s.xyz[69791].z(), double(0.3399392366409302f));
  EXPECT_EQ(s.Field("intensity")[69791], 36.0);
  Eigen::Vector3d lo = s.xyz[0], hi = s.xyz[0], sum = Eigen::Vector3d::Zero();
  for (const auto& p : s.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    sum += p;
  }
  EXPECT_NEAR(lo.x(), -23.75902, 1e-5);
  EXPECT_NEAR(hi.x(), 18.47993, 1e-5);
  EXPECT_NEAR(lo.y(), -52.00114, 1e-5);
  EXPECT_NEAR(sum.z() / double(s.size()), -0.6203002, 1e-6);
  const auto& intensity = s.Field("intensity");
  EXPECT_EQ(*std::max_element(intensity.begin(), intensity.end()), 187.0);

  const PointCloud t = ReadPly(target);
  ASSERT_EQ(t.size(), 69088u);
  const auto& ti = t.Field("intensity");
  EXPECT_EQ(*std::max_element(ti.begin(), ti.end()), 215.0);
  EXPECT_EQ(t.Field("intensity")[0], 68.0);
}

TEST(Ply, ReadsAsciiWithFacesAndListsInsideVertices) {
  ScratchDir dir;
  WriteFile(dir / "a.ply",
            "ply\r\nformat ascii 1.0\r\ncomment hand-made\r\nelement vertex 3\r\n"
            "property float32 x\r\nproperty float32 y\r\nproperty double z\r\n"
            "property list uchar int neighbours\r\nproperty int8 label\r\nproperty ushort ring\r\n"
            "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
            "1.5 -2 3.25 2 7 8 -3 12\r\n"
            "0 0 1e-3 0 127 0\r\n"
            "+4 5 6 1 9 -128 65535\r\n"
            "3 0 1 2\r\n");
  const PointCloud c = ReadPly(dir / "a.ply");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(1.5, -2, 3.25));
  EXPECT_EQ(c.xyz[1].z(), 1e-3);
  EXPECT_EQ(c.xyz[2], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.Field("label"), (std::vector<double>{-3, 127, -128}));
  EXPECT_EQ(c.Field("ring"), (std::vector<double>{12, 0, 65535}));
  EXPECT_EQ(c.FindField("label")->type, FieldType::kInt8);
  EXPECT_EQ(c.FindField("ring")->type, FieldType::kUInt16);
  EXPECT_FALSE(c.HasField("neighbours"));
}

TEST(Ply, ReadsBigEndianWithAnElementBeforeTheVertices) {
  // Bytes built here most-significant first, independently of the writer.
  std::string b =
      "ply\nformat binary_big_endian 1.0\nelement camera 2\nproperty list ushort uchar tag\nproperty short id\n"
      "element vertex 2\nproperty double x\nproperty float y\nproperty float z\nproperty uint tree_id\n"
      "property short dz\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  AppendBigEndian<uint16_t>(b, 3);
  b += "abc";
  AppendBigEndian<int16_t>(b, -1);
  AppendBigEndian<uint16_t>(b, 0);
  AppendBigEndian<int16_t>(b, 2);
  AppendBigEndian<double>(b, 612345.125);
  AppendBigEndian<float>(b, -0.5f);
  AppendBigEndian<float>(b, 1e-3f);
  AppendBigEndian<uint32_t>(b, 4000000000u);
  AppendBigEndian<int16_t>(b, -300);
  AppendBigEndian<double>(b, 1.0);
  AppendBigEndian<float>(b, 2.0f);
  AppendBigEndian<float>(b, 3.0f);
  AppendBigEndian<uint32_t>(b, 7);
  AppendBigEndian<int16_t>(b, 300);
  b += '\x03';  // the face: not needed, and here deliberately cut short
  ScratchDir dir;
  WriteFile(dir / "be.ply", b);
  const PointCloud c = ReadPly(dir / "be.ply");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.xyz[0], Eigen::Vector3d(612345.125, -0.5, double(1e-3f)));
  EXPECT_EQ(c.xyz[1], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.Field("tree_id"), (std::vector<double>{4000000000.0, 7}));
  EXPECT_EQ(c.Field("dz"), (std::vector<double>{-300, 300}));
}

PointCloud FieldZoo() {
  PointCloud c;
  for (int i = 0; i < 1000; ++i) c.xyz.emplace_back(0.001 * i, -2.5 + i, std::sin(i));
  const std::pair<const char*, FieldType> kinds[] = {
      {"u8", FieldType::kUInt8},   {"i8", FieldType::kInt8},    {"u16", FieldType::kUInt16},
      {"i16", FieldType::kInt16},  {"u32", FieldType::kUInt32}, {"i32", FieldType::kInt32},
      {"f32", FieldType::kFloat32}, {"f64", FieldType::kFloat64}};
  for (const auto& [name, type] : kinds) c.AddField(name, type);
  for (size_t i = 0; i < c.size(); ++i) {
    const double s = double(i);
    c.FindField("u8")->values[i] = double(i % 256);
    c.FindField("i8")->values[i] = double(int(i % 256) - 128);
    c.FindField("u16")->values[i] = s * 65;
    c.FindField("i16")->values[i] = -s * 32;
    c.FindField("u32")->values[i] = s * 4e6;
    c.FindField("i32")->values[i] = -s * 2e6;
    c.FindField("f32")->values[i] = double(float(s / 3));
    c.FindField("f64")->values[i] = s / 7;
  }
  return c;
}

class PlyRoundTrip : public ::testing::TestWithParam<PlyEncoding> {};

TEST_P(PlyRoundTrip, KeepsEveryFieldAndType) {
  ScratchDir dir;
  const PointCloud in = FieldZoo();
  WritePly(dir / "rt.ply", in, GetParam());
  const PointCloud out = ReadPly(dir / "rt.ply");
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    ASSERT_EQ(out.xyz[i], in.xyz[i].cast<float>().cast<double>()) << i;  // float x, y, z: small coordinates
  }
  ASSERT_EQ(out.fields().size(), in.fields().size());
  for (size_t f = 0; f < in.fields().size(); ++f) {
    EXPECT_EQ(out.fields()[f].name, in.fields()[f].name);
    EXPECT_EQ(out.fields()[f].type, in.fields()[f].type) << in.fields()[f].name;
    EXPECT_EQ(out.fields()[f].values, in.fields()[f].values) << in.fields()[f].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Encodings, PlyRoundTrip,
                         ::testing::Values(PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian,
                                           PlyEncoding::kBinaryBigEndian));

TEST(Ply, WritesBigEndianBytesAndDoublesForGeoreferencedClouds) {
  PointCloud c;
  c.xyz = {Eigen::Vector3d(612345.678, 5112345.25, 230.5)};
  c.AddField("ring", FieldType::kUInt16, 258);
  ScratchDir dir;
  WritePly(dir / "geo.ply", c, PlyEncoding::kBinaryBigEndian);
  const std::string b = ReadFile(dir / "geo.ply");
  const size_t body = b.find("end_header\n") + 11;
  EXPECT_NE(b.find("property double x\n"), std::string::npos);
  ASSERT_EQ(b.size(), body + 3 * 8 + 2);
  std::string expected;
  AppendBigEndian<double>(expected, 612345.678);
  AppendBigEndian<double>(expected, 5112345.25);
  AppendBigEndian<double>(expected, 230.5);
  AppendBigEndian<uint16_t>(expected, 258);
  EXPECT_EQ(b.substr(body), expected);
  EXPECT_EQ(ReadPly(dir / "geo.ply").xyz[0], c.xyz[0]);
}

TEST(Ply, ReportsBadFiles) {
  ScratchDir dir;
  WriteFile(dir / "notply.ply", "PLY\nformat ascii 1.0\nend_header\n");
  EXPECT_EQ(ErrorOf(dir / "notply.ply"), dir / "notply.ply" + ": not a PLY file (first line is not \"ply\")");
  WriteFile(dir / "kw.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproprety float x\nend_header\n");
  EXPECT_EQ(ErrorOf(dir / "kw.ply"), dir / "kw.ply" + ": bad PLY header line 4: unknown keyword 'proprety'");
  WriteFile(dir / "type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n");
  EXPECT_EQ(ErrorOf(dir / "type.ply"), dir / "type.ply" + ": bad PLY header line 4: unknown property type 'float16'");
  WriteFile(dir / "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                             "end_header\n1 2\n");
  EXPECT_EQ(ErrorOf(dir / "noz.ply"), dir / "noz.ply" + ": PLY vertex element lacks an x, y or z property");
  WriteFile(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_EQ(ErrorOf(dir / "noend.ply"), dir / "noend.ply" + ": bad PLY header: no end_header line");

  WritePly(dir / "full.ply", FieldZoo());
  std::string cut = ReadFile(dir / "full.ply");
  cut.resize(cut.size() - 5);
  WriteFile(dir / "cut.ply", cut);
  // Caught from the header's vertex count and the file's size, before reading.
  const std::string cut_error = ErrorOf(dir / "cut.ply");
  const std::string expected = dir / "cut.ply" + ": PLY data ends early (truncated file?): the header says 1000";
  EXPECT_EQ(cut_error.rfind(expected, 0), 0u) << cut_error;
  WritePly(dir / "full_ascii.ply", FieldZoo(), PlyEncoding::kAscii);
  std::string cut_ascii = ReadFile(dir / "full_ascii.ply");
  cut_ascii.resize(cut_ascii.size() / 2);
  WriteFile(dir / "cut_ascii.ply", cut_ascii);
  EXPECT_NE(ErrorOf(dir / "cut_ascii.ply").find("ends early"), std::string::npos);
}

}  // namespace
}  // namespace forestinv::io
