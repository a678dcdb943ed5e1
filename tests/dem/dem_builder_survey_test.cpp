// BuildDem and height normalisation on whole surveys: a tiny simulated one
// checked against the simulator's true DEM and stems, and the real TreeLS
// pine plot (terrestrial scan, no classes).
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/dem/dem_builder.hpp"
#include "forestinv/dem/ground_thin.hpp"
#include "forestinv/dem/height_normalize.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "support/test_support.hpp"

namespace forestinv::dem {
namespace {

using ::forestinv::testing::ScratchDir;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A 12 × 12 m plot on a 10° slope, 3 s of MID360 at a quarter of its rate.
class SimulatedSurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    const auto config = config::ResolveSections<config::SimConfig>(
        pipeline::FindSimPreset("demo-small"),
        {"scene.plot_size_x_m=12", "scene.plot_size_y_m=12", "scene.margin_m=4", "scene.slope_deg=10",
         "platform.duration_s=8", "platform.still_start_s=1", "sensor.points_per_second=100000"});
    pipeline::Simulate(config, (dir_->path() / "sim").string(), false);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Out(const std::string& name) { return (dir_->path() / "sim" / name).string(); }
  static ScratchDir* dir_;
};
ScratchDir* SimulatedSurveyTest::dir_ = nullptr;

TEST_F(SimulatedSurveyTest, DemMatchesTheTrueTerrainAndStemsStandAtBreastHeight) {
  const PointCloud map = io::ReadPointCloud(Out("truth_map.pcd"));
  const Raster truth = io::ReadGeoTiff(Out("dem.tif"));
  const std::vector<io::StampedPose> trajectory = io::ReadTum(Out("trajectory.tum"));
  const DemResult r = BuildDem(GroundPoints(map), CloudExtent(map), config::DemOptions());
  std::cout << "simulated survey: " << map.size() << " points, " << r.ground_points_in << " ground, "
            << r.ground_points_thinned << " thinned, " << r.rejected_above_neighbours << " rejected above, "
            << r.rejected_below_neighbours << " below, " << r.tin_cells << " tin cells (" << r.gap_cells
            << " bridged), " << r.filled_cells << " filled, " << r.nodata_cells << " nodata, "
            << r.build_s * 1000 << " ms\n";

  // Cells with data within 10 m of the path. The MID360's lowest beam is 7°
  // below the horizon, so from about 1 m up it first meets the ground 5–8 m
  // away: the path itself runs through a blind zone, bridged or nodata.
  double sum2 = 0, max_err = 0, sum2_all = 0;
  size_t cells = 0, cells_all = 0;
  for (int row = 0; row < r.dem.height; ++row) {
    for (int col = 0; col < r.dem.width; ++col) {
      const double x = r.dem.CellCentreX(col), y = r.dem.CellCentreY(row);
      const float v = r.dem.At(row, col);
      const double t = truth.Sample(x, y);
      if (r.dem.IsNodata(v) || std::isnan(t)) continue;
      sum2_all += (v - t) * (v - t);
      ++cells_all;
      bool near = false;
      for (size_t k = 0; k < trajectory.size() && !near; k += 10) {
        near = (trajectory[k].world_from_body.translation().head<2>() - Eigen::Vector2d(x, y)).norm() < 10.0;
      }
      if (!near) continue;
      sum2 += (v - t) * (v - t);
      max_err = std::max(max_err, std::abs(v - t));
      ++cells;
    }
  }
  ASSERT_GT(cells, 300u);
  const double rmse = std::sqrt(sum2 / cells);
  std::cout << "  DEM vs truth within 10 m of the path: rmse " << rmse * 100 << " cm, max " << max_err * 100
            << " cm over " << cells << " cells; all " << cells_all << " data cells: rmse "
            << std::sqrt(sum2_all / cells_all) * 100 << " cm\n";
  EXPECT_LE(rmse, 0.05);

  // Trunk returns within 5 cm of each stem's breast-height centre: their
  // height above the DEM against their height above the true terrain at the
  // same XY (which includes the slope across the stem's width), and about
  // 1.3 m (breast height is 1.3 m of arc along a stem leaning ≤ 5°).
  const std::vector<double> height = HeightAboveGround(map, r.dem);
  const auto& label = map.Field("label");
  const auto& tree_id = map.Field("tree_id");
  int trees_checked = 0;
  for (const auto& t : pipeline::ReadTruthTrees(Out("trees.csv"))) {
    std::vector<double> h, h_true;
    for (size_t i = 0; i < map.size(); ++i) {
      if (tree_id[i] != t.tree_id || label[i] != static_cast<double>(SemanticClass::kTrunk)) continue;
      if (std::abs(map.xyz[i].z() - t.breast_height_centre_m.z()) > 0.05 || std::isnan(height[i])) continue;
      h.push_back(height[i]);
      h_true.push_back(map.xyz[i].z() - truth.Sample(map.xyz[i].x(), map.xyz[i].y()));
    }
    if (h.size() < 20) continue;
    const double median = Median(h), median_true = Median(h_true);
    std::cout << "  tree " << t.tree_id << ": " << h.size() << " trunk points at breast height, median height "
              << median << " m (above the true terrain " << median_true << " m, breast height centre "
              << t.breast_height_centre_m.z() - t.z_base_m << " m above the base)\n";
    EXPECT_NEAR(median, median_true, 0.03) << "tree " << t.tree_id;
    EXPECT_NEAR(median, 1.3, 0.1) << "tree " << t.tree_id;
    ++trees_checked;
  }
  EXPECT_GE(trees_checked, 1);
}

TEST(RealPlotTest, TreeLsPinePlotGetsACompleteDemAndNonNegativeHeights) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("forest/treels_pine_plot.las", path);
  const PointCloud plot = io::ReadPointCloud(path);
  ASSERT_GT(plot.size(), 1000u);
  // A crude ground pick for the test only: the lowest point of every 0.5 m
  // cell. Cells under stems or shrubs give points above the ground, which the
  // outlier check is there to reject.
  const std::vector<Eigen::Vector3d> ground = ThinLowest(plot.xyz, 0.5);
  const DemExtent extent = CloudExtent(plot);
  const DemResult r = BuildDem(ground, extent, config::DemOptions());
  double z_min = INFINITY, z_max = -INFINITY;
  for (const auto& p : plot.xyz) z_min = std::min(z_min, p.z()), z_max = std::max(z_max, p.z());
  std::cout << "TreeLS pine plot: " << plot.size() << " points, extent " << extent.max_x_m - extent.min_x_m
            << " x " << extent.max_y_m - extent.min_y_m << " m, z " << z_min << ".." << z_max << "; "
            << ground.size() << " ground candidates, " << r.rejected_above_neighbours << " rejected above, "
            << r.rejected_below_neighbours << " below, " << r.tin_cells << " tin, " << r.filled_cells
            << " filled, " << r.nodata_cells << " nodata\n";

  // Inside the plot (cells whose centre is at least half a cell inside its
  // box) every cell has a value, within the plot's z range.
  float dem_min = INFINITY, dem_max = -INFINITY;
  size_t inner = 0, inner_nodata = 0;
  for (int row = 0; row < r.dem.height; ++row) {
    for (int col = 0; col < r.dem.width; ++col) {
      const double x = r.dem.CellCentreX(col), y = r.dem.CellCentreY(row);
      if (x < extent.min_x_m + 0.25 || x > extent.max_x_m - 0.25 || y < extent.min_y_m + 0.25 ||
          y > extent.max_y_m - 0.25) {
        continue;
      }
      ++inner;
      const float v = r.dem.At(row, col);
      if (r.dem.IsNodata(v)) {
        ++inner_nodata;
        continue;
      }
      dem_min = std::min(dem_min, v), dem_max = std::max(dem_max, v);
    }
  }
  ASSERT_GT(inner, 100u);
  EXPECT_EQ(inner_nodata, 0u);
  EXPECT_GE(dem_min, z_min);
  EXPECT_LE(dem_max, z_max);

  const std::vector<double> height = HeightAboveGround(plot, r.dem);
  size_t valid = 0, below = 0;
  double lowest = INFINITY;
  for (double h : height) {
    if (std::isnan(h)) continue;
    ++valid;
    below += h < -0.3;
    lowest = std::min(lowest, h);
  }
  std::cout << "  DEM " << dem_min << ".." << dem_max << " m; heights: " << valid << " valid, " << below
            << " below -0.3 m, lowest " << lowest << " m\n";
  EXPECT_GE(static_cast<double>(valid), 0.99 * plot.size());
  EXPECT_LE(static_cast<double>(below), 0.005 * valid);
}

}  // namespace
}  // namespace forestinv::dem
