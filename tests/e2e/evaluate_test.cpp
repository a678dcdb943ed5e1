// `forestinv evaluate` run as a user runs it, on small hand-written files
// whose answers are worked out in the comments.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/test_support.hpp"

namespace forestinv {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

void ExpectOneLineError(const testing::CommandResult& r, const std::string& path,
                        const std::string& problem) {
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(path));
  EXPECT_THAT(r.output, HasSubstr(problem));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

// The simulator's truth header; tree 4 is barely visible (5 %).
const char* kTruth =
    "tree_id,x_m,y_m,z_base_m,dbh_cm,height_m,lean_deg,forked,visible_fraction,bh_x_m,bh_y_m,bh_z_m\n"
    "1,0.0000,0.0000,0.0000,20.000,15.000,0.000,0,0.900,0.0000,0.0000,1.3000\n"
    "2,5.0000,0.0000,0.0000,30.000,20.000,0.000,0,0.800,5.0000,0.0000,1.3000\n"
    "3,10.0000,0.0000,0.0000,25.000,18.000,0.000,0,0.700,10.0000,0.0000,1.3000\n"
    "4,15.0000,0.0000,0.0000,12.000,10.000,0.000,0,0.050,15.0000,0.0000,1.3000\n";
// Our trees.csv: tree 10 at 0.5 m from truth 1 (+1 cm, +1 m), 11 at 0.2 m from
// truth 2 (−1 cm, −1 m), 12 on truth 3 without a DBH, 13 on nothing.
const char* kTrees =
    "tree_id,x_m,y_m,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,arc_coverage_deg,n_points,quality,"
    "quality_reason\n"
    "10,0.300,0.400,0.000,21.00,16.00,0.0346,0.30,200.0,400,ok,\n"
    "11,5.000,0.200,0.000,29.00,19.00,0.0661,0.30,200.0,400,ok,\n"
    "12,10.100,0.000,0.000,,,,,0.0,12,few_points,\"12 points, < 50\"\n"
    "13,30.000,0.000,0.000,10.00,9.00,0.0079,0.30,200.0,400,ok,\n";

class EvaluateInventoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFile(trees_, kTrees);
    WriteFile(truth_, kTruth);
  }
  std::string Args() const { return "--trees " + Quote(trees_) + " --truth " + Quote(truth_); }
  ScratchDir dir_;
  std::string trees_ = dir_ / "trees.csv", truth_ = dir_ / "truth.csv";
};

TEST_F(EvaluateInventoryTest, TablePrintsTheHandCheckedFigures) {
  const auto r = RunForestinv("evaluate inventory " + Args());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 3 of 4 truth trees found, 1 false alarm: recall = precision = F1 = 0.75.
  EXPECT_THAT(r.output, HasSubstr("recall                         0.750"));
  EXPECT_THAT(r.output, HasSubstr("precision                      0.750"));
  // DBH from trees 10 and 11 only: RMSE 1, bias 0, accuracy (95 + 96.67) / 2.
  EXPECT_THAT(r.output, HasSubstr("DBH (2 pairs)"));
  EXPECT_THAT(r.output, HasSubstr("mean relative accuracy         95.83 %"));
  EXPECT_THAT(r.output, HasSubstr("missed truth trees: 4"));
  EXPECT_THAT(r.output, HasSubstr("false positives: 13"));
}

TEST_F(EvaluateInventoryTest, JsonVisibilityRadiusAndMatchList) {
  auto r = RunForestinv("--quiet evaluate inventory --json --min-visible 0.1 " + Args());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  // Truth 4 (5 % visible) no longer counts: everything that counts was found.
  EXPECT_EQ(j["metrics"]["num_truth"], 3);
  EXPECT_EQ(j["metrics"]["true_positives"], 3);
  EXPECT_DOUBLE_EQ(j["metrics"]["recall"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["metrics"]["dbh_rmse_cm"].get<double>(), 1.0);
  EXPECT_NEAR(j["metrics"]["dbh_relative_accuracy_pct"].get<double>(), 50 * (0.95 + 29.0 / 30), 1e-9);
  EXPECT_TRUE(j["missed_truth_ids"].empty());
  EXPECT_EQ(j["false_positive_ids"], nlohmann::json::array({13}));
  ASSERT_EQ(j["matches"].size(), 3u);
  EXPECT_TRUE(j["matches"][2]["dbh_error_cm"].is_null());

  const std::string matches = dir_ / "matches.csv";
  r = RunForestinv("--quiet evaluate inventory --json --radius-m 0.45 --matches " + Quote(matches) + " " +
                   Args());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["metrics"]["true_positives"], 2);  // tree 10 is 0.5 m out
  EXPECT_EQ(j["false_positive_ids"], nlohmann::json::array({10, 13}));
  const std::string csv = ReadFile(matches);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 + 2 + 2) << csv;  // header, matched, missed, FP
  EXPECT_THAT(csv, HasSubstr("11,2,matched,0.200,29.00,30.00,-1.00,-1.00\n"));
  EXPECT_THAT(csv, HasSubstr(",4,missed,"));
}

// Tree 13 stands on a stem the inventory does not count (an uncounted file
// in the truth's columns, as the simulator writes saplings.csv): it is
// ignored, not a false positive — even with a DBH above the 7 cm threshold,
// which alone would have made it count.
TEST_F(EvaluateInventoryTest, AnEstimateOnAnUncountedTreeIsIgnored) {
  const std::string uncounted = dir_ / "saplings.csv";
  WriteFile(uncounted,
            "tree_id,x_m,y_m,z_base_m,dbh_cm,height_m,lean_deg,forked,visible_fraction,bh_x_m,bh_y_m,bh_z_m\n"
            "-1,30.1000,0.0000,0.0000,9.000,6.000,0.000,0,,30.1000,0.0000,1.3000\n");
  auto r = RunForestinv("--quiet evaluate inventory --json " + Args() + " --uncounted " + Quote(uncounted));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["truth_trees"], 4);
  EXPECT_EQ(j["uncounted_trees"], 1);
  EXPECT_EQ(j["metrics"]["num_truth"], 4);
  EXPECT_EQ(j["metrics"]["true_positives"], 3);
  EXPECT_EQ(j["metrics"]["false_positives"], 0);
  EXPECT_EQ(j["metrics"]["ignored_estimates"], 1);
  EXPECT_DOUBLE_EQ(j["metrics"]["precision"].get<double>(), 1.0);
  EXPECT_TRUE(j["false_positive_ids"].empty());
  EXPECT_EQ(j["metrics"]["num_dbh_pairs"], 2);  // an ignored pair adds no DBH error

  r = RunForestinv("evaluate inventory " + Args() + " --uncounted " + Quote(uncounted));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("and 1 uncounted trees (" + uncounted + ")"));
  EXPECT_THAT(r.output, Not(HasSubstr("false positives:")));

  r = RunForestinv("evaluate inventory " + Args() + " --uncounted " + Quote(dir_ / "missing.csv"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("missing.csv"));
}

// A georeferenced inventory against georeferenced truth: the map frame's
// x_m, y_m are meaningless to the truth, latitude and longitude are not. Each
// estimate is 1e-5° of latitude north of its tree: at 60° N, 1.114 m (the
// meridian radius of curvature there, 6 383 454 m, × 1e-5 × π/180).
TEST_F(EvaluateInventoryTest, GeodeticMatchesByLatitudeAndLongitude) {
  const std::string truth = dir_ / "geo_truth.csv", trees = dir_ / "geo_trees.csv";
  WriteFile(truth,
            "tree_id,x_m,y_m,dbh_cm,latitude_deg,longitude_deg\n"
            "1,0.0,0.0,20.0,60.000000000,25.000000000\n"
            "2,5.0,0.0,30.0,60.000000000,25.000090000\n");
  WriteFile(trees,
            "tree_id,x_m,y_m,latitude_deg,longitude_deg,dbh_cm,quality\n"
            "7,-40.0,12.0,60.000010000,25.000000000,21.0,ok\n"
            "8,-35.0,12.0,60.000010000,25.000090000,30.0,ok\n");
  const std::string args = "--trees " + Quote(trees) + " --truth " + Quote(truth);
  auto r = RunForestinv("--quiet evaluate inventory --json --geodetic --radius-m 2 " + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["metrics"]["true_positives"], 2);
  EXPECT_EQ(j["metrics"]["false_positives"], 0);
  EXPECT_NEAR(j["metrics"]["position_rmse_m"].get<double>(), 1.1141, 1e-3);
  EXPECT_DOUBLE_EQ(j["metrics"]["dbh_rmse_cm"].get<double>(), std::sqrt(0.5));
  // Without --geodetic the map coordinates match nothing.
  r = RunForestinv("--quiet evaluate inventory --json --radius-m 2 " + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["metrics"]["true_positives"], 0);
  // An inventory that was not georeferenced has nothing to compare.
  r = RunForestinv("evaluate inventory --geodetic " + Args());
  ExpectOneLineError(r, truth_, "latitude_deg");
}

// A SLAM map in its own frame: the truth turned by 90° about z and shifted
// by (100, 0). The trajectories (a straight line along x in the estimate's
// frame, along y in the truth's) give the transform, and with it every tree
// lands back where the frame-free comparison would put it.
TEST_F(EvaluateInventoryTest, TrajectoriesMoveTheTreesIntoTheTruthFrame) {
  // truth_from_estimate: (x, y) → (100 − y, x), so each tree of kTrees at
  // truth (x', y') is written at estimate (y', 100 − x').
  const char* moved =
      "tree_id,x_m,y_m,z_base_m,dbh_cm,height_m,basal_area_m2,fit_rmse_cm,arc_coverage_deg,n_points,quality,"
      "quality_reason\n"
      "10,0.400,99.700,0.000,21.00,16.00,0.0346,0.30,200.0,400,ok,\n"
      "11,0.200,95.000,0.000,29.00,19.00,0.0661,0.30,200.0,400,ok,\n"
      "12,0.000,89.900,0.000,,,,,0.0,12,few_points,\n"
      "13,0.000,70.000,0.000,10.00,9.00,0.0079,0.30,200.0,400,ok,\n";
  WriteFile(trees_, moved);
  std::string est, truth;
  for (int k = 0; k <= 20; ++k) {
    const double s = 1.0 * k, stamp = 100.0 + 0.5 * k;
    // Truth moves along +x from (0, 0); the estimate sees the same path along
    // −y from (0, 100), with its yaw turned by −90°.
    truth += fmt::format("{:.9f} {} 0 0 0 0 0 1\n", stamp, s);
    est += fmt::format("{:.9f} 0 {} 0 0 0 -0.7071067811865476 0.7071067811865476\n", stamp, 100.0 - s);
  }
  WriteFile(dir_ / "est.tum", est);
  WriteFile(dir_ / "truth.tum", truth);
  const auto plain = RunForestinv("--quiet evaluate inventory --json " + Args());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(nlohmann::json::parse(plain.output)["metrics"]["true_positives"], 0);  // frames differ: nothing matches
  const auto r = RunForestinv("--quiet evaluate inventory --json " + Args() + " --estimate-trajectory " +
                              Quote(dir_ / "est.tum") + " --truth-trajectory " + Quote(dir_ / "truth.tum"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["metrics"]["true_positives"], 3);
  EXPECT_EQ(j["false_positive_ids"], nlohmann::json::array({13}));
}

TEST_F(EvaluateInventoryTest, BadFilesAreOneLineErrors) {
  ExpectOneLineError(
      RunForestinv("evaluate inventory --trees /nonexistent/trees.csv --truth " + Quote(truth_)),
      "/nonexistent/trees.csv", "no such file");
  const std::string bad = dir_ / "bad.csv";
  WriteFile(bad, "tree_id,x_m,y_m,dbh_cm\n1,0,0,20\n2,1,one,20\n");
  ExpectOneLineError(RunForestinv("evaluate inventory --trees " + Quote(bad) + " --truth " + Quote(truth_)),
                     bad + ":3: column 'y_m'", "not a number");
  WriteFile(bad, "id,x,y\n1,0,0\n");
  ExpectOneLineError(RunForestinv("evaluate inventory --trees " + Quote(trees_) + " --truth " + Quote(bad)),
                     bad, "no column 'tree_id'");
  EXPECT_NE(RunForestinv("evaluate inventory --trees " + Quote(trees_)).exit_code, 0);  // --truth required
}

// A TUM line for a pose with a yaw.
std::string TumLine(double stamp_s, double x, double y, double z, double yaw_rad) {
  return fmt::format("{:.9f} {:.9f} {:.9f} {:.9f} 0 0 {:.12f} {:.12f}\n", stamp_s, x, y, z,
                     std::sin(yaw_rad / 2), std::cos(yaw_rad / 2));
}

TEST(EvaluateTrajectoryTest, ScaleDriftOnAStraightLineUnaligned) {
  ScratchDir dir;
  // Truth: 1 m/s along x for 20 s. Estimate: 1 % long, so pose k is 0.01·k m
  // off: max 0.2 m, mean 0.1 m, RMSE 0.01·√(Σk²/21) = 0.01·√(2870/21); each
  // 10 m stretch (starts 0..10: 11 of them) is 0.1 m long = 1 %.
  std::string truth = "# timestamp tx ty tz qx qy qz qw\n", est;
  for (int k = 0; k <= 20; ++k) {
    truth += TumLine(1000 + k, k, 0, 0, 0);
    est += TumLine(1000 + k, 1.01 * k, 0, 0, 0);
  }
  WriteFile(dir / "truth.tum", truth);
  WriteFile(dir / "est.tum", est);
  const std::string args = "--estimate " + Quote(dir / "est.tum") + " --truth " + Quote(dir / "truth.tum");
  auto r = RunForestinv("--quiet evaluate trajectory --no-align --json " + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["associated_poses"], 21);
  EXPECT_NEAR(j["ate_translation_m"]["max"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(j["ate_translation_m"]["mean"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(j["ate_translation_m"]["rmse"].get<double>(), 0.01 * std::sqrt(2870.0 / 21), 1e-6);
  EXPECT_EQ(j["rpe"]["segments"], 11);
  EXPECT_NEAR(j["rpe"]["translation_pct"].get<double>(), 1.0, 1e-5);
  EXPECT_NEAR(j["rpe"]["rotation_deg_per_100m"].get<double>(), 0.0, 1e-5);

  r = RunForestinv("evaluate trajectory --no-align --rpe-segment-m 5 " + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not aligned"));
  EXPECT_THAT(r.output, HasSubstr("RPE over 5.0 m (16 stretches): translation 1.000 %"));
}

TEST(EvaluateTrajectoryTest, RigidlyMovedLPathAlignsToZero) {
  ScratchDir dir;
  // Truth: 10 m along x, then 10 m along y, 1 m/s. Estimate: the same path in
  // a frame turned 90° and moved by (100, 50, 2), sampled half-way between the
  // truth stamps (interpolated truth); SE(3) alignment undoes it exactly.
  auto path = [](double t, double* x, double* y) {
    *x = std::min(t, 10.0);
    *y = std::max(t - 10.0, 0.0);
  };
  std::string truth, est;
  for (int k = 0; k <= 20; ++k) {
    double x, y;
    path(k, &x, &y);
    truth += TumLine(k, x, y, 0, 0);
    if (k < 20) {
      path(k + 0.5, &x, &y);
      est += TumLine(k + 0.5, 100 - y, 50 + x, 2, M_PI / 2);
    }
  }
  WriteFile(dir / "truth.tum", truth);
  WriteFile(dir / "est.tum", est);
  const std::string args = "--estimate " + Quote(dir / "est.tum") + " --truth " + Quote(dir / "truth.tum");
  // 1 s between truth poses is more than the default 0.1 s gap limit.
  EXPECT_THAT(RunForestinv("evaluate trajectory " + args).output, HasSubstr("0 of 20 estimate poses"));
  const auto r = RunForestinv("--quiet evaluate trajectory --json --max-gap-s 1.5 " + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["associated_poses"], 20);
  EXPECT_LT(j["ate_translation_m"]["max"].get<double>(), 1e-6);
  EXPECT_LT(j["ate_rotation_deg"]["max"].get<double>(), 1e-5);
  EXPECT_NEAR(j["alignment"]["rotation_deg"].get<double>(), 90, 1e-5);
  // As sampled: 9 m to (9.5, 0), the corner cut to (10, 0.5), 9 m more.
  EXPECT_NEAR(j["path_length_m"].get<double>(), 18 + std::sqrt(0.5), 1e-6);
  EXPECT_LT(j["rpe"]["translation_pct"].get<double>(), 1e-5);
}

TEST(EvaluateTrajectoryTest, BadFilesAreOneLineErrors) {
  ScratchDir dir;
  WriteFile(dir / "t.tum", TumLine(0, 0, 0, 0, 0) + TumLine(1, 1, 0, 0, 0) + TumLine(2, 2, 1, 0, 0));
  WriteFile(dir / "bad.tum", TumLine(0, 0, 0, 0, 0) + "1.0 1 2 3\n");
  WriteFile(dir / "later.tum",
            TumLine(100, 0, 0, 0, 0) + TumLine(101, 1, 0, 0, 0) + TumLine(102, 2, 1, 0, 0));
  const std::string good = Quote(dir / "t.tum");
  ExpectOneLineError(
      RunForestinv("evaluate trajectory --estimate " + Quote(dir / "bad.tum") + " --truth " + good),
      dir / "bad.tum" + ":2", "expected 'stamp tx ty tz qx qy qz qw'");
  ExpectOneLineError(
      RunForestinv("evaluate trajectory --estimate " + good + " --truth /nonexistent/truth.tum"),
      "/nonexistent/truth.tum", "no such file");
  ExpectOneLineError(
      RunForestinv("evaluate trajectory --estimate " + Quote(dir / "later.tum") + " --truth " + good),
      "evaluate trajectory", "0 of 3 estimate poses");
}

}  // namespace
}  // namespace forestinv
