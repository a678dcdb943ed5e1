// The stem fit and tree heights on simulated surveys, against the simulator's
// truth: two small plots (12 × 12 m, 10 s of MID360 at half its point rate,
// scene seeds 2 and 3), each tree's points taken from the truth map by its
// tree_id (trunk points for the stem, foliage for the crowns), heights above
// the true DEM. trees.csv's DBH is what a diameter tape reads: the convex
// girth at 1.3 m along the stem axis / π.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/trees/stem_fit.hpp"
#include "forestinv/trees/tree_height.hpp"
#include "support/test_support.hpp"

namespace forestinv::trees {
namespace {

struct Survey {
  PointCloud map;  // the truth map with height_m
  std::vector<sim::TreeTruth> truth;
  std::vector<StemPoints> stems;  // one per true tree, in trees.csv order
  std::vector<uint32_t> crown;    // foliage points
};

Survey Simulate(const ::forestinv::testing::ScratchDir& dir, int seed) {
  const std::string out = dir / ("sim" + std::to_string(seed));
  pipeline::Simulate(config::ResolveSections<config::SimConfig>(
                         pipeline::FindSimPreset("demo-small"),
                         {"run.seed=" + std::to_string(seed), "run.threads=2", "platform.duration_s=10",
                          "sensor.points_per_second=100000", "scene.plot_size_x_m=12",
                          "scene.plot_size_y_m=12", "scene.margin_m=4", "scene.density_stems_per_ha=900"}),
                     out, false);
  Survey s;
  s.truth = pipeline::ReadTruthTrees(out + "/trees.csv");
  s.map = io::ReadPointCloud(out + "/truth_map.pcd");
  const Raster dem = io::ReadGeoTiff(out + "/dem.tif");
  auto& height = s.map.AddField("height_m", FieldType::kFloat32);
  for (size_t i = 0; i < s.map.size(); ++i) {
    height[i] = s.map.xyz[i].z() - dem.Sample(s.map.xyz[i].x(), s.map.xyz[i].y());
  }
  const auto& label = s.map.Field("label");
  const auto& tree_id = s.map.Field("tree_id");
  std::map<int32_t, std::vector<uint32_t>> trunk;
  for (size_t i = 0; i < s.map.size(); ++i) {
    if (label[i] == static_cast<double>(SemanticClass::kTrunk) && tree_id[i] > 0) {
      trunk[static_cast<int32_t>(tree_id[i])].push_back(static_cast<uint32_t>(i));
    }
    if (label[i] == static_cast<double>(SemanticClass::kFoliage)) s.crown.push_back(static_cast<uint32_t>(i));
  }
  for (const auto& t : s.truth) s.stems.push_back({t.tree_id, trunk[t.tree_id]});
  return s;
}

class StemFitSurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ::forestinv::testing::ScratchDir();
    for (int seed : {2, 3}) {
      surveys_.push_back(Simulate(*dir_, seed));
      fits_.push_back(FitStems(surveys_.back().map, surveys_.back().stems, config::FitDbhOptions(), 1));
    }
  }
  static void TearDownTestSuite() {
    surveys_.clear();
    fits_.clear();
    delete dir_;
  }
  static ::forestinv::testing::ScratchDir* dir_;
  static std::vector<Survey> surveys_;
  static std::vector<std::vector<StemFit>> fits_;
};
::forestinv::testing::ScratchDir* StemFitSurveyTest::dir_ = nullptr;
std::vector<Survey> StemFitSurveyTest::surveys_;
std::vector<std::vector<StemFit>> StemFitSurveyTest::fits_;

// The inventory figure: trees seen over at least half their circumference.
TEST_F(StemFitSurveyTest, DbhAgainstTheTape) {
  double sum = 0, sum_sq = 0, sum_abs = 0;
  int n = 0, ok = 0;
  for (size_t s = 0; s < surveys_.size(); ++s) {
    for (size_t i = 0; i < surveys_[s].truth.size(); ++i) {
      const sim::TreeTruth& t = surveys_[s].truth[i];
      const StemFit& f = fits_[s][i];
      ASSERT_EQ(f.tree_id, t.tree_id);
      const double e_cm = f.dbh_m * 100 - t.dbh_cm;
      std::printf("survey %zu tree %2d: visible %.2f, DBH %5.2f cm, fit %5.2f cm, error %+.2f cm, %s (%s)\n",
                  s, t.tree_id, t.visible_fraction, t.dbh_cm, f.dbh_m * 100, e_cm, f.quality.c_str(),
                  f.reason.c_str());
      if (t.visible_fraction < 0.5 || t.sapling) continue;
      ASSERT_FALSE(std::isnan(f.dbh_m)) << t.tree_id;
      ++n;
      ok += f.ok ? 1 : 0;
      sum += e_cm;
      sum_sq += e_cm * e_cm;
      sum_abs += std::abs(e_cm);
      EXPECT_LT((f.breast_height_centre_m - t.breast_height_centre_m).norm(), 0.02) << t.tree_id;
    }
  }
  const double bias = sum / n, rmse = std::sqrt(sum_sq / n);
  std::printf(
      "DBH vs tape, %d trees visible >= 50 %%: bias %+.3f cm, RMSE %.3f cm, mean |error| %.3f cm, "
      "%d flagged ok\n",
      n, bias, rmse, sum_abs / n, ok);
  ASSERT_GE(n, 12);
  EXPECT_LE(rmse, 0.8);
  EXPECT_LE(std::abs(bias), 0.3);
  EXPECT_GE(ok, n * 9 / 10);
}

// Crowns go to the right stems, and each tree's height is the percentile of
// what it was given. Checked against the truth labels: the share of
// tree-labelled foliage given to its own tree, and the height against the
// same percentile of the tree's own labelled points. (A 10 s pass from the
// ground sees few tree tops, so both heights fall metres short of the true
// height; that is printed, not tested. Where crowns interlock, the nearest
// axis is not always the owner.)
TEST_F(StemFitSurveyTest, TreeHeightsFromAssignedCrowns) {
  int n = 0, close = 0;
  int64_t labelled_points = 0, own_points = 0;
  double sum_truth = 0;
  std::vector<double> abs_err;
  for (size_t s = 0; s < surveys_.size(); ++s) {
    const Survey& v = surveys_[s];
    const config::FitDbhOptions options;
    const auto axes = StemAxisPositions(v.map, v.stems, fits_[s]);
    const auto owner = AssignCrownPoints(v.map, v.crown, axes, options.crown_radius_m);
    const auto& tree_id = v.map.Field("tree_id");
    for (size_t k = 0; k < v.crown.size(); ++k) {
      const double id = tree_id[v.crown[k]];
      if (id <= 0 || owner[k] < 0) continue;
      ++labelled_points;
      own_points += v.stems[static_cast<size_t>(owner[k])].tree_id == static_cast<int32_t>(id) ? 1 : 0;
    }
    const auto heights = EstimateTreeHeights(v.map, v.stems, fits_[s], v.crown, options);
    const auto& h = v.map.Field("height_m");
    for (size_t i = 0; i < heights.size(); ++i) {
      std::vector<double> own;
      for (size_t j = 0; j < v.map.size(); ++j) {
        if (tree_id[j] == v.truth[i].tree_id) own.push_back(h[j]);
      }
      const double labelled = Percentile(&own, options.height_percentile);
      std::printf("survey %zu tree %2d: height %.2f m, from its labelled points %.2f m, true %.2f m\n", s,
                  heights[i].tree_id, heights[i].height_m, labelled, v.truth[i].height_m);
      ++n;
      close += std::abs(heights[i].height_m - labelled) <= 0.5 ? 1 : 0;
      abs_err.push_back(std::abs(heights[i].height_m - labelled));
      sum_truth += heights[i].height_m - v.truth[i].height_m;
    }
  }
  const double share = static_cast<double>(own_points) / static_cast<double>(labelled_points);
  std::printf(
      "crown points given to their own tree: %.1f %%; heights within 0.5 m of the labelled points' "
      "percentile: %d of %d (median difference %.2f m); mean error against the true height %+.2f m "
      "(tops unseen)\n",
      100 * share, close, n, Percentile(&abs_err, 50), sum_truth / n);
  // Nearest-axis assignment gives ~79 % at these 900 stems/ha of interlocking
  // crowns (measured); below 70 % something broke.
  EXPECT_GT(share, 0.7);
  EXPECT_GE(close, n * 3 / 4);
  EXPECT_LT(Percentile(&abs_err, 50), 0.2);
}

// The same survey on one thread and on two: identical fits.
TEST_F(StemFitSurveyTest, SameFitsForAnyThreadCount) {
  std::vector<StemFit> one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = FitStems(surveys_[0].map, surveys_[0].stems, config::FitDbhOptions(), 1);
  }
  ASSERT_EQ(one.size(), fits_[0].size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].quality, fits_[0][i].quality);
    EXPECT_EQ(one[i].dbh_m, fits_[0][i].dbh_m);
    EXPECT_EQ(one[i].breast_height_centre_m, fits_[0][i].breast_height_centre_m);
  }
}

}  // namespace
}  // namespace forestinv::trees
