// The inventory stages end to end on simulated plots, from the labelled truth
// map (isolating them from segmentation errors), against the simulator's
// inventory truth: issue 6's bars — detection recall and precision ≥ 0.98 for
// trees with DBH ≥ 7 cm whose stem was seen, DBH RMSE ≤ 0.8 cm, |bias| ≤
// 0.3 cm, mean relative accuracy ≥ 98.6 % (the paper's figure). Two plots: the
// demo's birches (seed 4) and a dense conifer stand with understory (seed 5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/eval/inventory_match.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/pipeline/stages.hpp"
#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;

// A stem counts as seen when the survey returned points from this share of its
// breast-height girth: enough for any inventory method to call it a stem.
constexpr double kMinVisibleFraction = 0.3;

struct Plot {
  std::string sim_dir, work_dir;
  std::vector<sim::TreeTruth> truth;
  RunReport first_run;
};

Plot SimulateAndRun(const ScratchDir& dir, const std::string& preset, int seed,
                    const std::vector<std::string>& extra) {
  Plot p;
  p.sim_dir = dir / (preset + std::to_string(seed));
  p.work_dir = dir / ("work_" + preset + std::to_string(seed));
  std::vector<std::string> sets = {"run.seed=" + std::to_string(seed), "run.threads=2",
                                   "sensor.points_per_second=100000",
                                   "scene.plot_size_x_m=12", "scene.plot_size_y_m=12", "scene.margin_m=4"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  Simulate(config::ResolveSections<config::SimConfig>(FindSimPreset(preset), sets), p.sim_dir, false);
  p.truth = ReadTruthTrees(p.sim_dir + "/trees.csv");
  const config::Config config = config::ResolveConfig("", {"general.threads=2"});
  RunRequest request;
  request.work_dir = p.work_dir;
  request.log_path = p.sim_dir + "/truth_map.pcd";
  p.first_run = Runner(Stages(), config).Run(request);
  return p;
}

std::vector<eval::EstimatedTree> Estimates(const std::string& work_dir) {
  const std::string path = work_dir + "/fit-dbh/stems.json";
  std::vector<eval::EstimatedTree> out;
  for (const auto& f : StemFitsFromJson(nlohmann::json::parse(ReadFile(path)), path)) {
    eval::EstimatedTree e;
    e.tree_id = f.tree_id;
    e.x_m = f.breast_height_centre_m.x();
    e.y_m = f.breast_height_centre_m.y();
    if (!std::isfinite(e.x_m)) {  // no section at breast height: place it by its base
      e.x_m = f.base_m.x();
      e.y_m = f.base_m.y();
    }
    e.dbh_cm = 100 * f.dbh_m;
    e.height_m = f.height_m;
    e.quality = f.quality;
    out.push_back(e);
  }
  return out;
}

std::vector<eval::TruthTree> Truth(const std::vector<sim::TreeTruth>& truth) {
  std::vector<eval::TruthTree> out;
  for (const auto& t : truth) {
    eval::TruthTree e;
    e.tree_id = t.tree_id;
    e.x_m = t.breast_height_centre_m.x();
    e.y_m = t.breast_height_centre_m.y();
    e.dbh_cm = t.dbh_cm;
    e.height_m = t.height_m;
    e.visible_fraction = t.visible_fraction;
    out.push_back(e);
  }
  return out;
}

class InventoryStagesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    // A third of the demo's lap: each stem seen from one side (visible 0.44–0.61).
    plots_.push_back(
        SimulateAndRun(*dir_, "demo-small", 4, {"platform.duration_s=25", "scene.density_stems_per_ha=900"}));
    // The lawn-mower path needs 30 s to pass the plot's stems (10 s covers one corner).
    plots_.push_back(SimulateAndRun(*dir_, "dense-conifer-understory", 5, {"platform.duration_s=30"}));
  }
  static void TearDownTestSuite() {
    plots_.clear();
    delete dir_;
  }
  static ScratchDir* dir_;
  static std::vector<Plot> plots_;
};
ScratchDir* InventoryStagesTest::dir_ = nullptr;
std::vector<Plot> InventoryStagesTest::plots_;

TEST_F(InventoryStagesTest, MeetsTheDetectionAndDbhBarsAgainstTheTruth) {
  std::vector<eval::EstimatedTree> estimated;
  std::vector<eval::TruthTree> truth;
  for (const Plot& p : plots_) {
    // Plots do not overlap in the matching: shift each by 1 km.
    const double shift = 1000.0 * static_cast<double>(&p - plots_.data());
    for (auto e : Estimates(p.work_dir)) {
      e.x_m += shift;
      estimated.push_back(e);
    }
    for (auto t : Truth(p.truth)) {
      t.x_m += shift;
      truth.push_back(t);
    }
  }
  eval::InventoryMatchOptions options;
  options.min_dbh_cm = 7.0;
  options.min_visible_fraction = kMinVisibleFraction;
  const eval::InventoryMatchResult r = eval::MatchInventory(estimated, truth, options);
  const eval::InventoryMetrics& m = r.metrics;
  std::printf("truth %d, estimated %d (ignored %d): TP %d FP %d FN %d; recall %.3f precision %.3f\n"
              "DBH over %d trees: RMSE %.3f cm, bias %+.3f cm, MAD %.3f cm, relative accuracy %.2f %%; "
              "height RMSE %.2f m, bias %+.2f m\n",
              m.num_truth, m.num_estimated, m.ignored_estimates, m.true_positives, m.false_positives,
              m.false_negatives, m.recall, m.precision, m.num_dbh_pairs, m.dbh_rmse_cm, m.dbh_bias_cm,
              m.dbh_mad_cm, m.dbh_relative_accuracy_pct, m.height_rmse_m, m.height_bias_m);
  for (const eval::TreeMatch& match : r.matches) {
    const eval::EstimatedTree& e = estimated[match.estimate_index];
    const eval::TruthTree& t = truth[match.truth_index];
    std::printf("tree %lld: truth %.2f cm (visible %.2f), estimate %.2f cm %s, error %+.2f cm\n",
                static_cast<long long>(t.tree_id), t.dbh_cm, t.visible_fraction, e.dbh_cm, e.quality.c_str(),
                match.dbh_error_cm);
  }
  for (int i : r.missed_truth) {
    std::printf("missed truth tree %lld: DBH %.1f cm, visible %.2f\n", static_cast<long long>(truth[i].tree_id),
                truth[i].dbh_cm, truth[i].visible_fraction);
  }
  ASSERT_GE(m.num_truth, 20);  // enough trees for the figures to mean something
  EXPECT_GE(m.recall, 0.98);
  EXPECT_GE(m.precision, 0.98);
  EXPECT_GE(m.num_dbh_pairs, m.true_positives - 1);  // (nearly) every found tree has a DBH
  EXPECT_LE(m.dbh_rmse_cm, 0.8);
  EXPECT_LE(std::abs(m.dbh_bias_cm), 0.3);
  EXPECT_GE(m.dbh_relative_accuracy_pct, 98.6);
}

TEST_F(InventoryStagesTest, EveryStageRanOnceAndASecondRunDoesNothing) {
  for (const Plot& p : plots_) {
    EXPECT_EQ(p.first_run.ran, (std::vector<std::string>{"segment", "normalize-dem", "cluster", "fit-dbh", "report"}));
  }
  const Plot& p = plots_[0];
  const config::Config config = config::ResolveConfig("", {"general.threads=2"});
  RunRequest request;
  request.work_dir = p.work_dir;
  EXPECT_TRUE(Runner(Stages(), config).Run(request).ran.empty());  // the log comes from the manifest
}

TEST_F(InventoryStagesTest, ReportTablesAgreeWithTheFits) {
  const Plot& p = plots_[0];
  const std::string csv = ReadFile(p.work_dir + "/report/trees.csv");
  std::istringstream lines(csv);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "tree_id,x_m,y_m,latitude_deg,longitude_deg,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,arc_coverage_deg,n_points,quality,"
            "quality_reason");
  int rows = 0;
  while (std::getline(lines, line)) rows += line.empty() ? 0 : 1;
  EXPECT_EQ(rows, static_cast<int>(Estimates(p.work_dir).size()));
  const auto summary = nlohmann::json::parse(ReadFile(p.work_dir + "/report/summary.json"));
  EXPECT_GT(summary["stems_per_ha"].get<double>(), 0);
  const std::string html = ReadFile(p.work_dir + "/report/report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  // The LAS map has a point for every map point, trunk code 64 among them.
  EXPECT_GT(std::ifstream(p.work_dir + "/report/map.las", std::ios::ate | std::ios::binary).tellg(), 1000);
}

}  // namespace
}  // namespace forestinv::pipeline
