// Stem clustering on simulated surveys' truth maps: the simulator's labels and
// its true DEM stand in for the segment and normalize-dem stages, so what is
// measured here is the clustering alone.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/trees/stem_clusters.hpp"
#include "support/test_support.hpp"

namespace forestinv::trees {
namespace {

using ::forestinv::testing::ScratchDir;

// Two quick surveys, as sparse and one-sided as a short drive makes them:
// demo-small's 16 × 16 m birch plot driven for 6 s with a MID360 at a fifth of
// its point rate, and the first 20 m of the VLP-16 backpack transect walked for
// 8 s, whose 16 rings cut stems into pieces along their axes (the merge's case).
struct Survey {
  const char* name;
  const char* preset;
  std::vector<std::string> overrides;
};
const Survey kSurveys[] = {
    {"Mid360Vehicle", "demo-small",
     {"scene.margin_m=4", "platform.duration_s=6", "platform.still_start_s=1", "sensor.points_per_second=40000",
      "run.threads=2"}},
    {"Vlp16Backpack", "backpack-vlp16-transect",
     {"scene.plot_size_x_m=20", "scene.margin_m=4", "platform.duration_s=8", "platform.still_start_s=1",
      "sensor.points_per_second=100000", "run.threads=2"}},
};

struct SurveyData {
  PointCloud map;  // truth map with height_m = z − true DEM
  std::vector<sim::TreeTruth> trees;
};

// Each survey is simulated once, on first use.
const SurveyData& Data(int which) {
  static SurveyData data[std::size(kSurveys)];
  static bool done[std::size(kSurveys)] = {};
  if (!done[which]) {
    const Survey& survey = kSurveys[which];
    const ScratchDir dir;
    const auto start = std::chrono::steady_clock::now();
    const std::string sim = (dir.path() / "sim").string();
    pipeline::Simulate(
        config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset(survey.preset), survey.overrides), sim,
        false);
    SurveyData& d = data[which];
    d.map = io::ReadPointCloud(sim + "/truth_map.pcd");
    d.trees = pipeline::ReadTruthTrees(sim + "/trees.csv");
    const Raster dem = io::ReadGeoTiff(sim + "/dem.tif");
    auto& height = d.map.AddField("height_m", FieldType::kFloat32);
    for (size_t i = 0; i < d.map.size(); ++i) {
      height[i] = d.map.xyz[i].z() - dem.Sample(d.map.xyz[i].x(), d.map.xyz[i].y());
    }
    std::printf("%s: simulated %zu points, %zu trees in %.1f s\n", survey.name, d.map.size(), d.trees.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    done[which] = true;
  }
  return data[which];
}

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

class StemClustersSurveyTest : public ::testing::TestWithParam<int> {};

TEST_P(StemClustersSurveyTest, EveryVisibleTreeIsOneClusterAndClustersAreTrees) {
  const SurveyData& data = Data(GetParam());
  const StemClusterResult r = ClusterStems(data.map, config::ClusterOptions());
  const auto& st = r.stats;
  std::printf("band %zu, noise %zu, dbscan %zu, splits %zu, merges %zu, high %zu, small %zu, stems %zu\n",
              st.band_points, st.noise_points, st.clusters_found, st.splits, st.merges, st.discarded_high,
              st.discarded_small, st.stems);
  int visible = 0, found = 0;
  for (const auto& t : data.trees) {
    if (t.visible_fraction < 0.3) continue;
    ++visible;
    int matches = 0;
    for (const auto& s : r.stems) matches += Matches(s, t);
    found += matches == 1;
    EXPECT_EQ(matches, 1) << "tree " << t.tree_id << " at (" << t.x_m << ", " << t.y_m << ") visible "
                          << t.visible_fraction;
  }
  int true_stems = 0;
  for (const auto& s : r.stems) {
    bool any = false;
    for (const auto& t : data.trees) any = any || Matches(s, t);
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

TEST_P(StemClustersSurveyTest, IdenticalForOneAndTwoThreads) {
  const SurveyData& data = Data(GetParam());
  StemClusterResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = ClusterStems(data.map, config::ClusterOptions());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = ClusterStems(data.map, config::ClusterOptions());
  }
  EXPECT_EQ(one.point_tree_id, two.point_tree_id);
  ASSERT_EQ(one.stems.size(), two.stems.size());
  for (size_t k = 0; k < one.stems.size(); ++k) {
    EXPECT_EQ(one.stems[k].point_indices, two.stems[k].point_indices);
    EXPECT_EQ(one.stems[k].base_xyz_m, two.stems[k].base_xyz_m);
  }
}

// A segmenter's mistakes, seeded: a share of trunk returns lost to foliage, a
// share of the other returns called trunk at random, and whole shrubs called
// trunk (every foliage point within 0.3 m of `shrubs` foliage points 0.5–2 m up).
PointCloud WithSegmentationErrors(const PointCloud& map, double lost_trunk, double false_trunk, int shrubs,
                                  uint64_t seed) {
  PointCloud noisy = map;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto& label = noisy.FindField("label")->values;
  const auto& height = noisy.Field("height_m");
  const double trunk = static_cast<double>(SemanticClass::kTrunk);
  const double foliage = static_cast<double>(SemanticClass::kFoliage);
  std::vector<Eigen::Vector3d> centres;
  std::uniform_int_distribution<size_t> pick(0, noisy.size() - 1);
  for (int tries = 0; static_cast<int>(centres.size()) < shrubs && tries < 1000000; ++tries) {
    const size_t i = pick(rng);
    if (label[i] == foliage && height[i] > 0.5 && height[i] < 2.0) centres.push_back(noisy.xyz[i]);
  }
  for (size_t i = 0; i < noisy.size(); ++i) {
    const double draw = u(rng);
    if (label[i] == trunk) {
      if (draw < lost_trunk) label[i] = foliage;
      continue;
    }
    bool in_shrub = false;
    if (label[i] == foliage) {
      for (const auto& c : centres) in_shrub = in_shrub || (noisy.xyz[i] - c).norm() < 0.3;
    }
    if (in_shrub || draw < false_trunk) label[i] = trunk;
  }
  return noisy;
}

// Observed with the defaults: recall 11/11 and 14/15, precision 12/13 and 19/21
// (the false stems are foliage masses spanning over half a metre, for fit-dbh's
// circle test to reject). The bounds guard the span rule: without it precision
// falls to 0.7–0.8.
TEST_P(StemClustersSurveyTest, ToleratesSegmentationErrors) {
  const SurveyData& data = Data(GetParam());
  const PointCloud noisy = WithSegmentationErrors(data.map, 0.3, 0.05, 30, 7);
  const StemClusterResult r = ClusterStems(noisy, config::ClusterOptions());
  int visible = 0, found = 0, true_stems = 0;
  for (const auto& t : data.trees) {
    if (t.visible_fraction < 0.3) continue;
    ++visible;
    int matches = 0;
    for (const auto& s : r.stems) matches += Matches(s, t);
    found += matches == 1;
  }
  for (const auto& s : r.stems) {
    bool any = false;
    for (const auto& t : data.trees) any = any || Matches(s, t);
    true_stems += any;
  }
  std::printf("with segmentation errors: recall %d/%d, precision %d/%zu, discarded short %zu\n", found, visible,
              true_stems, r.stems.size(), r.stats.discarded_short);
  EXPECT_GE(found, 0.9 * visible);
  EXPECT_GE(true_stems, 0.85 * static_cast<double>(r.stems.size()));
}

INSTANTIATE_TEST_SUITE_P(Surveys, StemClustersSurveyTest, ::testing::Range(0, static_cast<int>(std::size(kSurveys))),
                         [](const ::testing::TestParamInfo<int>& param) { return kSurveys[param.param].name; });

}  // namespace
}  // namespace forestinv::trees
