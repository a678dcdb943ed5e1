#include "forestinv/io/las.hpp"

#include <gtest/gtest.h>

#include <map>

#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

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

}  // namespace
}  // namespace forestinv::io
