// BuildDem on analytic surfaces with known truth: planes, a paraboloid,
// injected vegetation, holes and borders.
#include "forestinv/dem/dem_builder.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "forestinv/core/error.hpp"
#include "forestinv/dem/ground_thin.hpp"

namespace forestinv::dem {
namespace {

using Surface = std::function<double(double, double)>;

double Slope20(double x, double y) { return 50.0 + std::tan(20 * M_PI / 180) * (0.8 * x + 0.6 * y); }
double Bowl(double x, double y) { return 10.0 + 0.05 * ((x - 10) * (x - 10) + (y - 10) * (y - 10)); }

// Irregular (uniform random) samples of `z` over [x0, x1] × [y0, y1], skipping
// those for which `skip` is true.
std::vector<Eigen::Vector3d> Sample(const Surface& z, size_t n, uint64_t seed, double x0 = 0, double y0 = 0,
                                    double x1 = 20, double y1 = 20,
                                    const std::function<bool(double, double)>& skip = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1);
  std::vector<Eigen::Vector3d> p;
  p.reserve(n);
  while (p.size() < n) {
    const double x = ux(rng), y = uy(rng);
    if (skip && skip(x, y)) continue;
    p.emplace_back(x, y, z(x, y));
  }
  return p;
}

struct Errors {
  double max_m = 0, rmse_m = 0;
  size_t cells = 0;
};
// Compares the data cells of `dem` with the surface at their centres.
Errors Compare(const Raster& dem, const Surface& z) {
  Errors e;
  double sum2 = 0;
  for (int r = 0; r < dem.height; ++r) {
    for (int c = 0; c < dem.width; ++c) {
      if (dem.IsNodata(dem.At(r, c))) continue;
      const double d = dem.At(r, c) - z(dem.CellCentreX(c), dem.CellCentreY(r));
      e.max_m = std::max(e.max_m, std::abs(d));
      sum2 += d * d;
      ++e.cells;
    }
  }
  e.rmse_m = e.cells ? std::sqrt(sum2 / e.cells) : 0;
  return e;
}

const DemExtent kPlot{0, 0, 20, 20};

TEST(DemBuilderTest, GridIsSnappedOutwardsToCellMultiples) {
  const Raster g = MakeDemGrid({600000.2, 6500000.1, 600010.3, 6500004.9}, 0.5);
  EXPECT_DOUBLE_EQ(g.origin_x_m, 600000.0);
  EXPECT_DOUBLE_EQ(g.origin_y_m, 6500005.0);
  EXPECT_EQ(g.width, 21);   // 600000.0 .. 600010.5
  EXPECT_EQ(g.height, 10);  // 6500000.0 .. 6500005.0
  EXPECT_TRUE(g.IsNodata(g.At(0, 0)));
  const Raster point = MakeDemGrid({3, 3, 3, 3}, 0.5);
  EXPECT_EQ(point.width, 1);
  EXPECT_EQ(point.height, 1);
  EXPECT_THROW(MakeDemGrid({1, 0, 0, 1}, 0.5), Error);
  EXPECT_THROW(MakeDemGrid({0, 0, NAN, 1}, 0.5), Error);
}

TEST(DemBuilderTest, PlaneWithA20DegreeSlopeIsReproducedToUnderOneCentimetre) {
  const auto ground = Sample(Slope20, 30000, 1);
  // Half a metre of border around the data: extrapolated from the hull.
  const DemResult r = BuildDem(ground, {-0.5, -0.5, 20.5, 20.5}, config::DemOptions());
  EXPECT_EQ(r.dem.width, 42);
  EXPECT_EQ(r.dem.height, 42);
  EXPECT_EQ(r.ground_points_in, ground.size());
  EXPECT_EQ(r.rejected_above_neighbours, 0u);
  EXPECT_EQ(r.rejected_below_neighbours, 0u);
  EXPECT_EQ(r.ground_points_used, r.ground_points_thinned);
  EXPECT_EQ(r.nodata_cells, 0u);
  EXPECT_EQ(r.tin_cells, 1600u);
  EXPECT_EQ(r.filled_cells, 42u * 42 - 1600);
  const Errors e = Compare(r.dem, Slope20);
  EXPECT_LE(e.max_m, 0.01) << "rmse " << e.rmse_m;
  std::cout << "20° plane: max error " << e.max_m * 1000 << " mm, rmse " << e.rmse_m * 1000 << " mm over "
            << e.cells << " cells; " << r.ground_points_used << " TIN vertices, " << r.build_s * 1000 << " ms\n";
}

TEST(DemBuilderTest, ParaboloidIsReproducedWithinItsLinearInterpolationError) {
  const auto ground = Sample(Bowl, 30000, 2);
  const DemResult r = BuildDem(ground, kPlot, config::DemOptions());
  EXPECT_EQ(r.rejected_above_neighbours + r.rejected_below_neighbours, 0u);
  const Errors e = Compare(r.dem, Bowl);
  // Linear interpolation of curvature 0.1 /m over edges of ~0.15 m errs by
  // ~k·h²/8 < 1 mm; the extrapolated border cells add a little.
  EXPECT_LE(e.rmse_m, 0.002);
  EXPECT_LE(e.max_m, 0.01);
  std::cout << "paraboloid: max error " << e.max_m * 1000 << " mm, rmse " << e.rmse_m * 1000 << " mm\n";
}

TEST(DemBuilderTest, InjectedVegetationIsRejectedAndTheDemStaysWithinThreeCentimetres) {
  auto ground = Sample(Slope20, 30000, 3);
  // 5 % "vegetation" labelled ground, 0.2–1.0 m above the surface.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 20.0), up(0.2, 1.0);
  const size_t injected = ground.size() / 20;
  for (size_t i = 0; i < injected; ++i) {
    const double x = u(rng), y = u(rng);
    ground.emplace_back(x, y, Slope20(x, y) + up(rng));
  }
  // Thinning already drops the vegetation points that share a cell with lower
  // ground; the outlier check must reject every one that survives it.
  size_t surviving = 0;
  for (const auto& p : ThinLowest(ground, config::DemOptions().thin_cell_m)) {
    surviving += p.z() - Slope20(p.x(), p.y()) > 0.1;
  }
  ASSERT_GT(surviving, 100u);
  const DemResult r = BuildDem(ground, kPlot, config::DemOptions());
  EXPECT_EQ(r.rejected_above_neighbours, surviving);
  const Errors e = Compare(r.dem, Slope20);
  EXPECT_LE(e.max_m, 0.03);
  std::cout << "vegetation: " << injected << " injected, " << surviving << " survive thinning, "
            << r.rejected_above_neighbours << " rejected; max error " << e.max_m * 1000 << " mm\n";

  // The same points without the check: the test can fail.
  config::DemOptions lax;
  lax.max_above_neighbours_m = 100;
  EXPECT_GT(Compare(BuildDem(ground, kPlot, lax).dem, Slope20).max_m, 0.1);
}

TEST(DemBuilderTest, HolesAreBridgedAndFarCellsAreNodata) {
  // Ground over [0, 20]² but for a 3 × 3 m gap at (5..8, 5..8) and a 6 × 6 m
  // gap at (12..18, 12..18); the extent reaches 5 m past the data to the east.
  const auto skip = [](double x, double y) {
    return (x > 5 && x < 8 && y > 5 && y < 8) || (x > 12 && x < 18 && y > 12 && y < 18);
  };
  const auto ground = Sample(Slope20, 30000, 5, 0, 0, 20, 20, skip);
  const DemResult r = BuildDem(ground, {0, 0, 25, 20}, config::DemOptions());
  const Raster& dem = r.dem;
  const auto value_at = [&](double x, double y) {
    return dem.At(static_cast<int>((dem.origin_y_m - y) / 0.5), static_cast<int>((x - dem.origin_x_m) / 0.5));
  };
  // The small gap: bridged by the TIN, exact on a plane.
  EXPECT_NEAR(value_at(6.6, 6.6), Slope20(6.75, 6.75), 1e-3);
  // The big gap: its rim (within 2 m of data) is bridged, its centre is nodata.
  EXPECT_NEAR(value_at(13.1, 15.1), Slope20(13.25, 15.25), 1e-3);
  EXPECT_TRUE(dem.IsNodata(value_at(15.1, 15.1)));
  // East of the data: filled up to 1 m out (the plane is extrapolated exactly), then nodata.
  EXPECT_NEAR(value_at(20.6, 10.1), Slope20(20.75, 10.25), 1e-3);
  EXPECT_TRUE(dem.IsNodata(value_at(21.6, 10.1)));
  EXPECT_TRUE(dem.IsNodata(value_at(24.9, 10.1)));
  EXPECT_GT(r.gap_cells, 0u);
  // The big gap's outermost bridged cells (centres 13.75 and 16.25) are 1.75 m
  // from the data; the next ones in, 2.25 m, are past the 2 m limit.
  EXPECT_GT(r.max_gap_m, 1.7);
  EXPECT_LE(r.max_gap_m, 2.0);
  EXPECT_EQ(r.tin_cells + r.filled_cells + r.nodata_cells, static_cast<size_t>(dem.width * dem.height));
  const Errors e = Compare(dem, Slope20);
  EXPECT_LE(e.max_m, 0.01);
  // Per the options: 10 × 40 columns east of x = 21 and the core of the big gap.
  EXPECT_GE(r.nodata_cells, 8u * 40 + 16);
  std::cout << "holes: " << r.tin_cells << " tin cells (" << r.gap_cells << " bridged), " << r.filled_cells
            << " filled, " << r.nodata_cells << " nodata, max gap " << r.max_gap_m << " m\n";
}

TEST(DemBuilderTest, NoGroundGivesAnAllNodataRaster) {
  const DemResult none = BuildDem({}, kPlot, config::DemOptions());
  EXPECT_EQ(none.nodata_cells, 1600u);
  EXPECT_EQ(none.ground_points_used, 0u);
  // Collinear ground spans no triangle: nothing to interpolate from.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 200; ++i) line.emplace_back(0.1 * i, 10.0, 5.0);
  const DemResult r = BuildDem(line, kPlot, config::DemOptions());
  EXPECT_EQ(r.tin_cells, 0u);
  EXPECT_EQ(r.nodata_cells, 1600u);
}

TEST(DemBuilderTest, ResultDoesNotDependOnThreadCount) {
  auto ground = Sample(Bowl, 20000, 6);
  DemResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = BuildDem(ground, kPlot, config::DemOptions());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = BuildDem(ground, kPlot, config::DemOptions());
  }
  EXPECT_EQ(one.dem.values, two.dem.values);
  EXPECT_EQ(one.tin_triangles, two.tin_triangles);
}

TEST(DemBuilderTest, GroundPointsAreThoseLabelledGround) {
  PointCloud cloud;
  auto& label = cloud.AddField("label", FieldType::kUInt8);
  for (int i = 0; i < 10; ++i) {
    cloud.xyz.emplace_back(i, 0, i);
    label.push_back(i % 3 == 0 ? 1 : 2);
  }
  const auto ground = GroundPoints(cloud);
  ASSERT_EQ(ground.size(), 4u);
  EXPECT_EQ(ground[1], Eigen::Vector3d(3, 0, 3));
  EXPECT_THROW(GroundPoints(cloud, "class"), Error);
  const DemExtent e = CloudExtent(cloud);
  EXPECT_EQ(e.min_x_m, 0);
  EXPECT_EQ(e.max_x_m, 9);
  EXPECT_THROW(CloudExtent(PointCloud()), Error);
}

}  // namespace
}  // namespace forestinv::dem
