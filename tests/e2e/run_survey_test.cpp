// `forestinv run` on a simulated survey bag, as a user runs it: odometry →
// segment (geometric) → normalize-dem → cluster → fit-dbh → report, scored
// against the simulator's truth with `forestinv evaluate`. A guard on the
// whole chain, not issue 8's accuracy bars. Measured when written: ATE RMSE
// 2.4 cm (max 3.7); detection recall 0.75 (9 of 12 stems: the geometric
// segmenter misses thin stems whose PCA ball holds their whole section),
// precision 1.0, F1 0.86; DBH RMSE 2.5 cm, bias −1.9 cm on the odometry map
// against −0.1 cm on the truth map — the map, not the fit, is what is left.
// That was the odometry's 0.3–0.5 % short trajectory (planes through foliage;
// odometry_options.hpp, plane_max_thickness_m, then map_voxel_m); the
// thresholds below are the measurements of 2026-12-20/22 with some margin.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "support/test_support.hpp"

namespace forestinv {
namespace {

using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::testing::HasSubstr;

TEST(RunSurveyTest, BagToInventoryThenNothingToDo) {
  ScratchDir dir;
  const std::string sim = dir / "sim", work = dir / "work";
  // With a GNSS receiver (the simulator's default error: 1 m bias wandering
  // over a minute): the fixes only georeference, so the figures below are the
  // same as without them.
  auto r = RunForestinv("--quiet simulate --preset demo-small --seed 6 --set platform.duration_s=40 "
                        "--set gnss.enabled=true --out '" + sim + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string run = "--quiet run '" + sim + "/survey.bag' --work '" + work +
                          "' --set 'input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]'";
  r = RunForestinv(run);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("report: " + work + "/report/report.html"));
  EXPECT_THAT(r.output, HasSubstr("georeferenced (GNSS"));

  r = RunForestinv("--quiet evaluate trajectory --json --estimate '" + work + "/odometry/trajectory.tum' --truth '" +
                   sim + "/trajectory.tum'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto trajectory = nlohmann::json::parse(r.output);
  // Measured 2026-12-22: RMSE 0.76 cm, max 1.49 cm (1.04 / 1.61 with the
  // 0.1 m registration map of 2026-12-20; 2.18 / 3.7 cm before the tight
  // plane gate of odometry.plane_max_thickness_m).
  EXPECT_LT(trajectory["ate_translation_m"]["rmse"].get<double>(), 0.02);
  EXPECT_LT(trajectory["ate_translation_m"]["max"].get<double>(), 0.04);

  r = RunForestinv("--quiet evaluate inventory --json --min-visible 0.3 --trees '" + work +
                   "/report/trees.csv' --truth '" + sim + "/trees.csv' --uncounted '" + sim +
                   "/saplings.csv' --estimate-trajectory '" + work +
                   "/odometry/trajectory.tum' --truth-trajectory '" + sim + "/trajectory.tum'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto inventory = nlohmann::json::parse(r.output)["metrics"];
  EXPECT_GE(inventory["num_truth"].get<int>(), 10);
  // 12 of 12 found; the 2 extra rows, both flagged few_points (no DBH), stand
  // on saplings (saplings.csv): ignored, so precision 1.0 (0.857 when they
  // counted as false positives).
  EXPECT_GE(inventory["precision"].get<double>(), 0.95);
  EXPECT_GE(inventory["ignored_estimates"].get<int>(), 1);
  EXPECT_GE(inventory["recall"].get<double>(), 0.9);
  EXPECT_LT(inventory["position_rmse_m"].get<double>(), 0.10);
  // Measured 2026-12-22: DBH RMSE 0.57 cm, bias −0.13 cm, with the output
  // map keeping each voxel's nearest observation (0.70 / −0.47 with the first
  // seen; 2026-12-20: 0.80 / −0.54; 2.13 / −1.98 cm before the plane gate).
  EXPECT_LT(inventory["dbh_rmse_cm"].get<double>(), 0.9);
  EXPECT_LT(std::abs(inventory["dbh_bias_cm"].get<double>()), 0.5);

  // Absolute positions from the fixes alone: every tree within a few metres
  // (the GNSS bias), found by latitude and longitude.
  r = RunForestinv("--quiet evaluate inventory --json --geodetic --radius-m 4 --min-visible 0.3 --trees '" + work +
                   "/report/trees.csv' --truth '" + sim + "/trees.csv' --uncounted '" + sim + "/saplings.csv'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto geodetic = nlohmann::json::parse(r.output)["metrics"];
  std::printf("georeferenced inventory: recall %.3f, absolute position RMSE %.2f m\n",
              geodetic["recall"].get<double>(), geodetic["position_rmse_m"].get<double>());
  EXPECT_GE(geodetic["recall"].get<double>(), 0.9);
  EXPECT_LT(geodetic["position_rmse_m"].get<double>(), 1.5);  // measured 2026-12-24: 0.60 m

  r = RunForestinv(run);  // a second run finds everything up to date
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("nothing to do"));
}

}  // namespace
}  // namespace forestinv
