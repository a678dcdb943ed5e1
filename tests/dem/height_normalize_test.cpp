#include "forestinv/dem/height_normalize.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

namespace forestinv::dem {
namespace {

// A 10 × 10 m DEM of the plane z = 100 + 0.2 x − 0.1 y, cells 0.5 m, origin (0, 10).
Raster PlaneDem() {
  Raster dem(20, 20, 0.0, 10.0, 0.5, 0.0f);
  for (int r = 0; r < dem.height; ++r) {
    for (int c = 0; c < dem.width; ++c) {
      dem.At(r, c) = static_cast<float>(100 + 0.2 * dem.CellCentreX(c) - 0.1 * dem.CellCentreY(r));
    }
  }
  return dem;
}

TEST(HeightNormalizeTest, HeightIsZMinusTheBilinearDem) {
  const Raster dem = PlaneDem();
  std::mt19937_64 rng(1);
  // Inside the outermost cell centres: in the outer half-cell Raster::Sample
  // holds the edge value instead of extrapolating the plane.
  std::uniform_real_distribution<double> u(0.25, 9.75), h(-1.0, 30.0);
  std::vector<Eigen::Vector3d> points;
  std::vector<double> truth;
  for (int i = 0; i < 10000; ++i) {
    const double x = u(rng), y = u(rng), above = h(rng);
    points.emplace_back(x, y, 100 + 0.2 * x - 0.1 * y + above);
    truth.push_back(above);
  }
  const std::vector<double> height = HeightAboveGround(points, dem);
  ASSERT_EQ(height.size(), points.size());
  // Bilinear interpolation of a plane is exact; float storage costs ~1e-5 m.
  for (size_t i = 0; i < height.size(); ++i) ASSERT_NEAR(height[i], truth[i], 3e-5) << i;
}

TEST(HeightNormalizeTest, NanOutsideTheDemAndNextToNodata) {
  Raster dem = PlaneDem();
  dem.At(10, 10) = dem.nodata;
  const std::vector<Eigen::Vector3d> points{
      {-1.0, 5.0, 0.0}, {5.0, 11.0, 0.0}, {dem.CellCentreX(10), dem.CellCentreY(10), 100.0}, {2.0, 2.0, 101.0}};
  const std::vector<double> height = HeightAboveGround(points, dem);
  EXPECT_TRUE(std::isnan(height[0]));
  EXPECT_TRUE(std::isnan(height[1]));
  EXPECT_TRUE(std::isnan(height[2]));
  EXPECT_NEAR(height[3], 101.0 - (100 + 0.4 - 0.2), 1e-5);
}

TEST(HeightNormalizeTest, CloudOverloadAndThreadCountIndependence) {
  const Raster dem = PlaneDem();
  PointCloud cloud;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  for (int i = 0; i < 50000; ++i) cloud.xyz.emplace_back(u(rng), u(rng), u(rng) + 100);
  std::vector<double> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = HeightAboveGround(cloud, dem);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = HeightAboveGround(cloud.xyz, dem);
  }
  EXPECT_EQ(one, two);
}

// A sloping plane with a 3 × 3 hole and a nodata strip along the east edge:
// the hole and the strip are filled with the plane's own values, the strip
// only within the fill distance.
TEST(HeightNormalizeTest, ExtendIntoNodataContinuesTheSurfaceUpToTheDistance) {
  Raster dem(20, 10, 0.0, 10.0, 1.0, 0.0f);
  for (int r = 0; r < dem.height; ++r) {
    for (int c = 0; c < dem.width; ++c) {
      dem.At(r, c) = static_cast<float>(0.1 * dem.CellCentreX(c));
    }
  }
  for (int r = 4; r <= 6; ++r) {
    for (int c = 4; c <= 6; ++c) dem.At(r, c) = dem.nodata;
  }
  for (int r = 0; r < dem.height; ++r) {
    for (int c = 14; c < dem.width; ++c) dem.At(r, c) = dem.nodata;
  }
  size_t filled = 0;
  const Raster out = ExtendIntoNodata(dem, 3.0, &filled);
  for (int r = 4; r <= 6; ++r) {
    for (int c = 4; c <= 6; ++c) {
      EXPECT_NEAR(out.At(r, c), 0.1 * dem.CellCentreX(c), 1e-4) << r << "," << c;
    }
  }
  for (int r = 0; r < dem.height; ++r) {
    EXPECT_NEAR(out.At(r, 16), 0.1 * dem.CellCentreX(16), 1e-4) << r;  // 3 cells from the data
    EXPECT_TRUE(out.IsNodata(out.At(r, 17))) << r;   // 4 cells away: stays nodata
  }
  EXPECT_EQ(filled, 9u + 3u * 10u);
  size_t none = 1;
  const Raster same = ExtendIntoNodata(dem, 0.0, &none);
  EXPECT_EQ(none, 0u);
  EXPECT_EQ(same.values, dem.values);
}

}  // namespace
}  // namespace forestinv::dem
