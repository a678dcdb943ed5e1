// Stem clustering on a simulated survey's truth map: the simulator's labels and
// its true DEM stand in for the segment and normalize-dem stages, so what is
// measured here is the clustering alone.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/trees/stem_clusters.hpp"
#include "support/test_support.hpp"

namespace forestinv::trees {
namespace {

using ::forestinv::testing::ScratchDir;

// A 16 × 16 m birch plot (demo-small's) driven for 6 s at a fifth of the MID360's
// point rate: a dozen trees, seen from one short stretch of path, as sparse and
// one-sided as a quick survey makes them.
config::SimConfig SurveyConfig() {
  return config::ResolveSections<config::SimConfig>(
      pipeline::FindSimPreset("demo-small"),
      {"scene.margin_m=4", "platform.duration_s=6", "platform.still_start_s=1", "sensor.points_per_second=40000",
       "run.threads=2"});
}

class StemClustersSurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    const auto start = std::chrono::steady_clock::now();
    const std::string sim = (dir_->path() / "sim").string();
    pipeline::Simulate(SurveyConfig(), sim, false);
    map_ = new PointCloud(io::ReadPointCloud(sim + "/truth_map.pcd"));
    trees_ = new std::vector<sim::TreeTruth>(pipeline::ReadTruthTrees(sim + "/trees.csv"));
    const Raster dem = io::ReadGeoTiff(sim + "/dem.tif");
    auto& height = map_->AddField("height_m", FieldType::kFloat32);
    for (size_t i = 0; i < map_->size(); ++i) {
      height[i] = map_->xyz[i].z() - dem.Sample(map_->xyz[i].x(), map_->xyz[i].y());
    }
    std::printf("simulated %zu points, %zu trees in %.1f s\n", map_->size(), trees_->size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  static void TearDownTestSuite() {
    delete map_;
    delete trees_;
    delete dir_;
  }

  static ScratchDir* dir_;
  static PointCloud* map_;
  static std::vector<sim::TreeTruth>* trees_;
};
ScratchDir* StemClustersSurveyTest::dir_ = nullptr;
PointCloud* StemClustersSurveyTest::map_ = nullptr;
std::vector<sim::TreeTruth>* StemClustersSurveyTest::trees_ = nullptr;

constexpr double kBreastHeightM = 1.3;
constexpr double kMatchRadiusM = 0.3;

// A stem matches a tree when its base is within kMatchRadiusM of the tree's
// position at the ground, or its axis at breast height within kMatchRadiusM of
// the tree's breast-height centre.
bool Matches(const StemCluster& s, const sim::TreeTruth& t) {
  const double at_base = (s.base_xyz_m.head<2>() - Eigen::Vector2d(t.x_m, t.y_m)).norm();
  const Eigen::Vector3d& d = s.axis_direction;
  const Eigen::Vector3d at_bh_point = s.base_xyz_m + d * ((t.breast_height_centre_m.z() - s.base_xyz_m.z()) / d.z());
  const double at_bh = (at_bh_point - t.breast_height_centre_m).head<2>().norm();
  return std::min(at_base, at_bh) <= kMatchRadiusM;
}

TEST_F(StemClustersSurveyTest, EveryVisibleTreeIsOneClusterAndClustersAreTrees) {
  const StemClusterResult r = ClusterStems(*map_, config::ClusterOptions());
  const auto& st = r.stats;
  std::printf("band %zu, noise %zu, dbscan %zu, splits %zu, merges %zu, high %zu, small %zu, stems %zu\n",
              st.band_points, st.noise_points, st.clusters_found, st.splits, st.merges, st.discarded_high,
              st.discarded_small, st.stems);
  int visible = 0, found = 0;
  for (const auto& t : *trees_) {
    int matches = 0;
    for (const auto& s : r.stems) matches += Matches(s, t);
    std::printf("tree %d at (%.2f, %.2f) dbh %.1f cm visible %.2f: %d clusters\n", t.tree_id, t.x_m, t.y_m,
                t.dbh_cm, t.visible_fraction, matches);
    if (t.visible_fraction < 0.3) continue;
    ++visible;
    found += matches == 1;
    EXPECT_EQ(matches, 1) << "tree " << t.tree_id << " visible " << t.visible_fraction;
  }
  int true_stems = 0;
  for (const auto& s : r.stems) {
    bool any = false;
    for (const auto& t : *trees_) any = any || Matches(s, t);
    true_stems += any;
    if (!any) {
      std::printf("stem %d at (%.2f, %.2f, %.2f) with %zu points matches no tree\n", s.tree_id, s.base_xyz_m.x(),
                  s.base_xyz_m.y(), s.base_xyz_m.z(), s.num_points);
    }
  }
  const double recall = visible ? static_cast<double>(found) / visible : 0;
  const double precision = r.stems.empty() ? 0 : static_cast<double>(true_stems) / r.stems.size();
  std::printf("recall %d/%d = %.3f, precision %d/%zu = %.3f\n", found, visible, recall, true_stems,
              r.stems.size(), precision);
  EXPECT_GE(visible, 5);  // the survey saw enough trees to mean something
  EXPECT_GE(precision, 0.98);
}

TEST_F(StemClustersSurveyTest, IdenticalForOneAndTwoThreads) {
  StemClusterResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = ClusterStems(*map_, config::ClusterOptions());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = ClusterStems(*map_, config::ClusterOptions());
  }
  EXPECT_EQ(one.point_tree_id, two.point_tree_id);
  ASSERT_EQ(one.stems.size(), two.stems.size());
  for (size_t k = 0; k < one.stems.size(); ++k) EXPECT_EQ(one.stems[k].base_xyz_m, two.stems[k].base_xyz_m);
}

}  // namespace
}  // namespace forestinv::trees
