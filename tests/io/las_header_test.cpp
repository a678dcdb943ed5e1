#include "forestinv/io/las_header.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/crs.hpp"
#include "forestinv/io/las.hpp"
#include "io/las_fixtures.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using forestinv::testing::ReadFile;
using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using las_test::ErrorOf;
using las_test::HandMadeLas12;
using las_test::Put;
using las_test::SyntheticCloud;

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

// The header alone: the fields and the Extra Bytes names, without the points.
TEST(Las, ReadLasHeaderDescribesTheFile) {
  ScratchDir dir;
  WriteFile(dir / "hand.las", HandMadeLas12());
  const LasHeader h = ReadLasHeader(dir / "hand.las");
  EXPECT_EQ(h.version_major, 1);
  EXPECT_EQ(h.version_minor, 2);
  EXPECT_EQ(h.point_format, 1);
  EXPECT_EQ(h.record_length, 44);
  EXPECT_EQ(h.point_count, 2u);
  EXPECT_EQ(h.scale, Eigen::Vector3d::Constant(0.01));
  EXPECT_EQ(h.offset, Eigen::Vector3d(100, 200, 0));
  EXPECT_EQ(h.extra_fields, (std::vector<std::string>{"height_cm", "normal[0]", "normal[1]", "normal[2]"}));
  try {
    ReadLasHeader(dir / "absent.las");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "absent.las" + ": no such file");
  }
}

TEST(LasCrs, WktVlrRoundTripsAndLocalFilesHaveNone) {
  ScratchDir dir;
  const std::string wkt = CrsWktOfEpsg(25832);  // ETRS89 / UTM 32N
  ASSERT_FALSE(wkt.empty());
  EXPECT_EQ(EpsgOfCrsWkt(wkt), 25832);
  const PointCloud cloud = SyntheticCloud(false);
  WriteLas(dir / "geo.las", cloud, wkt);
  EXPECT_EQ(ReadLasHeader(dir / "geo.las").crs_wkt, wkt);
  LasHeader header;
  const PointCloud back = ReadLas(dir / "geo.las", &header);
  EXPECT_EQ(header.crs_wkt, wkt);
  EXPECT_EQ(back.size(), cloud.size());
  WriteLas(dir / "local.las", cloud);
  EXPECT_EQ(ReadLasHeader(dir / "local.las").crs_wkt, "");
  EXPECT_EQ(EpsgOfCrsWkt(""), 0);
  EXPECT_EQ(EpsgOfCrsWkt("not wkt"), 0);
}

// LAS 1.2 files name their CRS with GeoTIFF keys: the projected key (3072)
// wins over the geographic one (2048); "user-defined" (32767) names nothing.
TEST(LasCrs, GeoKeyDirectoryGivesTheEpsgCode) {
  const auto directory = [](std::vector<std::array<uint16_t, 4>> keys) {
    std::string b(8 + 8 * keys.size(), '\0');
    Put<uint16_t>(b, 0, 1);
    Put<uint16_t>(b, 2, 1);
    Put<uint16_t>(b, 6, uint16_t(keys.size()));
    for (size_t k = 0; k < keys.size(); ++k) {
      for (int f = 0; f < 4; ++f) Put<uint16_t>(b, 8 + 8 * k + 2 * f, keys[k][f]);
    }
    return b;
  };
  const std::string both = directory({{1024, 0, 1, 1}, {2048, 0, 1, 4258}, {3072, 0, 1, 25833}});
  EXPECT_EQ(EpsgOfCrsWkt(las::CrsFromGeoKeys(both.data(), both.size())), 25833);
  const std::string geographic = directory({{2048, 0, 1, 4326}});
  EXPECT_EQ(EpsgOfCrsWkt(las::CrsFromGeoKeys(geographic.data(), geographic.size())), 4326);
  const std::string user = directory({{3072, 0, 1, 32767}});
  EXPECT_EQ(las::CrsFromGeoKeys(user.data(), user.size()), "");
  EXPECT_EQ(las::CrsFromGeoKeys(both.data(), 4), "");  // too short to hold a directory
}

// A GeoKeyDirectory VLR in a real LAS 1.2 file is found and read.
TEST(LasCrs, Las12WithGeoKeysHasACrs) {
  ScratchDir dir;
  std::string b = HandMadeLas12();
  // Insert a GeoKeyDirectory VLR after the Extra Bytes VLR: one more VLR, the
  // points move back by its size.
  std::string keys(8 + 8, '\0');
  Put<uint16_t>(keys, 0, 1);
  Put<uint16_t>(keys, 6, 1);
  Put<uint16_t>(keys, 8, 3072);
  Put<uint16_t>(keys, 12, 1);
  Put<uint16_t>(keys, 14, 32633);
  std::string vlr(54, '\0');
  std::memcpy(&vlr[2], "LASF_Projection", 15);
  Put<uint16_t>(vlr, 18, 34735);
  Put<uint16_t>(vlr, 20, uint16_t(keys.size()));
  vlr += keys;
  const uint32_t point_offset = las_test::Get<uint32_t>(b, 96);
  b.insert(point_offset, vlr);
  Put<uint32_t>(b, 96, point_offset + uint32_t(vlr.size()));
  Put<uint32_t>(b, 100, 2);
  WriteFile(dir / "keys.las", b);
  LasHeader header;
  const PointCloud cloud = ReadLas(dir / "keys.las", &header);
  EXPECT_EQ(EpsgOfCrsWkt(header.crs_wkt), 32633);
  EXPECT_EQ(cloud.size(), 2u);
}

}  // namespace
}  // namespace forestinv::io
