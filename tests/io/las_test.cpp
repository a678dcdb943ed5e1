#include "forestinv/io/las.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;

template <class T>
void Put(std::string& bytes, size_t at, T v) {
  std::memcpy(&bytes[at], &v, sizeof v);
}
template <class T>
T Get(const std::string& bytes, size_t at) {
  T v;
  std::memcpy(&v, &bytes[at], sizeof v);
  return v;
}

std::map<int, size_t> Histogram(const std::vector<double>& values) {
  std::map<int, size_t> h;
  for (double v : values) ++h[int(v)];
  return h;
}

// Every point inside the header's bounds, and the bounds reached (within one scale step).
void ExpectBoundsMatchHeader(const PointCloud& cloud, const LasHeader& header) {
  Eigen::Vector3d lo = cloud.xyz[0], hi = cloud.xyz[0];
  for (const auto& p : cloud.xyz) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(lo[a], header.min_xyz[a], header.scale[a]) << "axis " << a;
    EXPECT_NEAR(hi[a], header.max_xyz[a], header.scale[a]) << "axis " << a;
  }
}

TEST(Las, ReadsPdalSimpleFormat3) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("las/pdal_simple.las", path);
  LasHeader header;
  const PointCloud cloud = ReadLas(path, &header);
  EXPECT_EQ(header.version_major, 1);
  EXPECT_EQ(header.version_minor, 2);
  EXPECT_EQ(header.point_format, 3);
  EXPECT_EQ(header.point_count, 1065u);
  EXPECT_DOUBLE_EQ(header.scale.x(), 0.01);
  ASSERT_EQ(cloud.size(), 1065u);
  ExpectBoundsMatchHeader(cloud, header);

  // First and last records, decoded independently with Python's struct module.
  EXPECT_NEAR(cloud.xyz[0].x(), 637012.24, 1e-6);
  EXPECT_NEAR(cloud.xyz[0].y(), 849028.31, 1e-6);
  EXPECT_NEAR(cloud.xyz[0].z(), 431.66, 1e-6);
  EXPECT_EQ(cloud.Field("intensity")[0], 143);
  EXPECT_DOUBLE_EQ(cloud.Field("gps_time")[0], 245380.78254962614);
  EXPECT_EQ(cloud.Field("red")[0], 68);
  EXPECT_EQ(cloud.Field("green")[0], 77);
  EXPECT_EQ(cloud.Field("blue")[0], 88);
  EXPECT_NEAR(cloud.xyz[1064].x(), 637342.85, 1e-6);
  EXPECT_EQ(cloud.Field("intensity")[1064], 116);

  EXPECT_EQ(Histogram(cloud.Field("classification")), (std::map<int, size_t>{{1, 789}, {2, 276}}));
  // Returns per return number equal the header's legacy "points by return" (925, 114, 21, 5).
  EXPECT_EQ(Histogram(cloud.Field("return_number")),
            (std::map<int, size_t>{{1, 925}, {2, 114}, {3, 21}, {4, 5}}));
  EXPECT_EQ(Histogram(cloud.Field("number_of_returns")).at(1), 789u);
  EXPECT_EQ(cloud.FindField("gps_time")->type, FieldType::kFloat64);
  EXPECT_EQ(cloud.FindField("intensity")->type, FieldType::kUInt16);
}

TEST(Las, ReadsAutzenWithClasses) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("las/pdal_autzen_trim.las", path);
  LasHeader header;
  const PointCloud cloud = ReadLas(path, &header);
  EXPECT_EQ(header.point_count, 110000u);
  ASSERT_EQ(cloud.size(), 110000u);
  ExpectBoundsMatchHeader(cloud, header);
  EXPECT_EQ(Histogram(cloud.Field("classification")), (std::map<int, size_t>{{1, 83893}, {2, 26107}}));
  const auto returns = Histogram(cloud.Field("return_number"));
  EXPECT_EQ(returns.at(1), 99257u);
  EXPECT_EQ(returns.at(2), 9021u);
  EXPECT_EQ(returns.at(3), 1623u);
  EXPECT_EQ(returns.at(4), 99u);
  EXPECT_NEAR(cloud.xyz[0].z(), 411.19, 1e-6);
  EXPECT_EQ(cloud.Field("red")[109999], 64);
}

TEST(Las, ReadsTreeLsPlotFormat0WithTerrain) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("forest/treels_pine_plot.las", path);
  LasHeader header;
  const PointCloud cloud = ReadLas(path, &header);
  EXPECT_EQ(header.point_format, 0);
  ASSERT_EQ(cloud.size(), 114024u);
  ExpectBoundsMatchHeader(cloud, header);
  EXPECT_NEAR(header.min_xyz.z(), 49.0418, 1e-4);
  EXPECT_NEAR(header.max_xyz.z(), 69.3673, 1e-4);
  EXPECT_FALSE(cloud.HasField("gps_time"));  // format 0 has neither time nor colour
  EXPECT_FALSE(cloud.HasField("red"));
  EXPECT_EQ(Histogram(cloud.Field("classification")), (std::map<int, size_t>{{0, 114024}}));
  EXPECT_NEAR(cloud.xyz[0].x(), 0.1984, 1e-9);
  EXPECT_NEAR(cloud.xyz[0].y(), 1.9917, 1e-9);
  EXPECT_NEAR(cloud.xyz[0].z(), 50.1963, 1e-9);
}

TEST(Las, ReadsSingleTreesWithNormalisedHeights) {
  std::string pine, spruce;
  FORESTINV_REQUIRE_SHARED("forest/treels_pine.las", pine);
  FORESTINV_REQUIRE_SHARED("forest/treels_spruce.las", spruce);
  LasHeader pine_header, spruce_header;
  const PointCloud pine_cloud = ReadLas(pine, &pine_header);
  const PointCloud spruce_cloud = ReadLas(spruce, &spruce_header);
  EXPECT_EQ(pine_cloud.size(), 73851u);
  EXPECT_EQ(spruce_cloud.size(), 83392u);
  ExpectBoundsMatchHeader(pine_cloud, pine_header);
  ExpectBoundsMatchHeader(spruce_cloud, spruce_header);
  EXPECT_NEAR(pine_header.max_xyz.z(), 19.9359, 1e-4);    // tree heights
  EXPECT_NEAR(spruce_header.max_xyz.z(), 16.6930, 1e-4);
  EXPECT_EQ(ReadLasHeader(pine).point_count, 73851u);
}

// A cloud with every kind of field the pipeline writes, at UTM-like coordinates.
PointCloud SyntheticCloud(bool with_rgb) {
  PointCloud cloud;
  const int n = 500;
  for (int i = 0; i < n; ++i) cloud.xyz.emplace_back(612345.678 + 0.013 * i, 5112345.5 - 0.007 * i, 230.25 + 0.001 * i);
  auto& intensity = cloud.AddField("intensity", FieldType::kUInt16);
  auto& cls = cloud.AddField("classification", FieldType::kUInt8);
  auto& gps = cloud.AddField("gps_time", FieldType::kFloat64);
  auto& rn = cloud.AddField("return_number", FieldType::kUInt8);
  auto& nr = cloud.AddField("number_of_returns", FieldType::kUInt8);
  for (int i = 0; i < n; ++i) {
    intensity[size_t(i)] = (i * 131) % 65536;
    cls[size_t(i)] = i % 7;
    gps[size_t(i)] = 1.7e9 + i * 1e-5;
    rn[size_t(i)] = 1 + i % 3;
    nr[size_t(i)] = 3;
  }
  if (with_rgb) {
    auto& red = cloud.AddField("red", FieldType::kUInt16);
    for (int i = 0; i < n; ++i) red[size_t(i)] = 1000 + i;
  }
  auto& label = cloud.AddField("label", FieldType::kUInt8);
  auto& tree = cloud.AddField("tree_id", FieldType::kInt32);
  auto& height = cloud.AddField("height_m", FieldType::kFloat32);
  auto& ring = cloud.AddField("ring", FieldType::kUInt16);
  auto& dt = cloud.AddField("time_offset_ns", FieldType::kInt32);
  auto& wide = cloud.AddField("range_m", FieldType::kFloat64);
  for (int i = 0; i < n; ++i) {
    label[size_t(i)] = i % 4;
    tree[size_t(i)] = i % 5 == 0 ? -1 : i / 5;
    height[size_t(i)] = double(float(0.1 * i));
    ring[size_t(i)] = i % 128;
    dt[size_t(i)] = -50'000'000 + 200'000 * i;
    wide[size_t(i)] = 1.0 / (i + 1);
  }
  return cloud;
}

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

// LAS 1.2 format 1 written byte by byte: gps time, an undocumented extra byte
// pair, a scaled int16 and a deprecated 3-float array.
std::string HandMadeLas12() {
  const int record = 28 + 2 + 2 + 12;
  const int vlr = 54 + 3 * 192;
  std::string b(227 + vlr + 2 * record, '\0');
  std::memcpy(&b[0], "LASF", 4);
  b[24] = 1;
  b[25] = 2;
  Put<uint16_t>(b, 94, 227);
  Put<uint32_t>(b, 96, 227 + vlr);
  Put<uint32_t>(b, 100, 1);
  b[104] = 1;
  Put<uint16_t>(b, 105, record);
  Put<uint32_t>(b, 107, 2);
  for (int a = 0; a < 3; ++a) Put<double>(b, 131 + 8 * a, 0.01);
  Put<double>(b, 155, 100.0);
  Put<double>(b, 163, 200.0);
  size_t v = 227;
  std::memcpy(&b[v + 2], "LASF_Spec", 9);
  Put<uint16_t>(b, v + 18, 4);
  Put<uint16_t>(b, v + 20, 3 * 192);
  size_t d = v + 54;
  b[d + 2] = 0;  // undocumented
  b[d + 3] = 2;  // ... 2 bytes
  d += 192;
  b[d + 2] = 4;     // short
  b[d + 3] = 0x08;  // scale present
  std::memcpy(&b[d + 4], "height_cm", 9);
  Put<double>(b, d + 112, 0.5);
  d += 192;
  b[d + 2] = 29;  // 3 × float
  std::memcpy(&b[d + 4], "normal", 6);
  for (int p = 0; p < 2; ++p) {
    const size_t r = 227 + vlr + size_t(p) * record;
    Put<int32_t>(b, r, 1234 + p);
    Put<int32_t>(b, r + 4, -500);
    Put<int32_t>(b, r + 8, 7);
    Put<uint16_t>(b, r + 12, 900);
    b[r + 14] = char(2 | (4 << 3));  // return 2 of 4
    b[r + 15] = char(5 | 0x80);      // class 5, withheld flag set
    Put<double>(b, r + 20, 42.5 + p);
    Put<uint16_t>(b, r + 28, 0xBEEF);  // undocumented bytes
    Put<int16_t>(b, r + 30, int16_t(-7 + p));
    Put<float>(b, r + 32, 0.25f);
    Put<float>(b, r + 36, -1.0f);
    Put<float>(b, r + 40, 3.0f);
  }
  return b;
}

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

std::string ErrorOf(const std::string& path) {
  try {
    ReadLas(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Las, RejectsFilesThatAreNotLas) {
  ScratchDir dir;
  WriteFile(dir / "short.las", "LASF too short");
  EXPECT_EQ(ErrorOf(dir / "short.las"), dir / "short.las" + ": not a LAS file (only 14 bytes)");
  std::string wrong = HandMadeLas12();
  std::memcpy(&wrong[0], "LASX", 4);
  WriteFile(dir / "sig.las", wrong);
  EXPECT_EQ(ErrorOf(dir / "sig.las"), dir / "sig.las" + ": not a LAS file (signature \"LASX\", expected \"LASF\")");
  EXPECT_EQ(ErrorOf(dir / "absent.las"), dir / "absent.las" + ": no such file");
}

TEST(Las, RejectsImpossibleHeaders) {
  ScratchDir dir;
  auto patched = [&](const std::string& name, auto patch) {
    std::string b = HandMadeLas12();
    patch(b);
    WriteFile(dir / name, b);
    return ErrorOf(dir / name);
  };
  const std::string header_size = patched("hs.las", [](std::string& b) { Put<uint16_t>(b, 94, 100); });
  EXPECT_NE(header_size.find("bad LAS header: header size 100 is impossible"), std::string::npos) << header_size;
  const std::string record = patched("rl.las", [](std::string& b) { Put<uint16_t>(b, 105, 20); });
  EXPECT_NE(record.find("bad LAS header: point record length 20 is shorter than the 28 bytes of point format 1"),
            std::string::npos)
      << record;
  const std::string count = patched("n.las", [](std::string& b) { Put<uint32_t>(b, 107, 1000); });
  EXPECT_NE(count.find("bad LAS header: 1000 points of 44 bytes"), std::string::npos) << count;
  const std::string extras = patched("eb.las", [](std::string& b) { Put<uint16_t>(b, 105, 40); });
  EXPECT_NE(extras.find("Extra Bytes VLR describes 16 bytes per point but records have 12"), std::string::npos)
      << extras;
  const std::string laz = patched("laz.las", [](std::string& b) { b[104] = char(0x80 | 1); });
  EXPECT_NE(laz.find("LAZ-compressed"), std::string::npos) << laz;
  const std::string format = patched("fmt.las", [](std::string& b) { b[104] = 11; });
  EXPECT_NE(format.find("bad LAS header: unknown point data format 11"), std::string::npos) << format;
  const std::string version = patched("ver.las", [](std::string& b) { b[25] = 9; });
  EXPECT_NE(version.find("bad LAS header: unsupported version 1.9"), std::string::npos) << version;
}

TEST(Las, TruncatedFileIsABadHeader) {
  ScratchDir dir;
  WriteLas(dir / "full.las", SyntheticCloud(false));
  std::string b = ReadFile(dir / "full.las");
  b.resize(b.size() - 10);
  WriteFile(dir / "cut.las", b);
  const std::string e = ErrorOf(dir / "cut.las");
  EXPECT_EQ(e.rfind(dir / "cut.las" + ": bad LAS header: 500 points of 53 bytes", 0), 0u) << e;
  EXPECT_NE(e.find("(truncated?)"), std::string::npos) << e;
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
