// The back-end on a simulated MID360 loop survey (paper-birch-25m shrunk to a
// 14 × 14 m plot and driven at 1 m/s, so that one figure-eight lap, 56 s,
// closes its loops in a test's time; the full 180 s survey is measured by
// bench/odometry_lio_bench): loops are found and verified, the corrected
// trajectory meets the bar (ATE RMSE ≤ 2 cm, max ≤ 10 cm), the map is rebuilt
// from the corrected poses with every scan's points, the result is the same
// on 1 and 2 threads; and the trajectory/map correction itself on a hand-made
// case.
#include "forestinv/odometry/back_end.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/odometry/lidar_inertial_odometry.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "odometry/trajectory_alignment.hpp"
#include "support/test_support.hpp"

namespace forestinv::odometry {
namespace {

Eigen::Isometry3d Pose(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

TEST(CorrectTrajectoryAndMap, InterpolatesBetweenKeyframesAndMovesMapPoints) {
  // Keyframes at 0 and 10 s; the second moved 1 m along x by the optimisation.
  const std::vector<int64_t> stamps = {0, 10'000'000'000};
  const std::vector<Eigen::Isometry3d> odometry = {Pose(0, 0, 0), Pose(5, 0, 0)};
  const std::vector<Eigen::Isometry3d> optimised = {Pose(0, 0, 0), Pose(6, 0, 0)};
  std::vector<io::StampedPose> trajectory = {
      {0, Pose(0, 0, 0)}, {5'000'000'000, Pose(2.5, 0, 0)}, {10'000'000'000, Pose(5, 0, 0)}, {12'000'000'000, Pose(6, 0, 0)}};
  PointCloud map;
  map.xyz = {{2.52, 1.02, 0}, {2.53, 1.03, 0}, {6, 1, 0}};  // two from scan 1, one from scan 3
  map.AddField("intensity", FieldType::kFloat32) = {1, 2, 3};
  map.AddField("scan_index", FieldType::kUInt32) = {1, 1, 3};
  CorrectTrajectoryAndMap(stamps, odometry, optimised, &trajectory, &map);
  EXPECT_NEAR(trajectory[1].world_from_body.translation().x(), 3.0, 1e-9);  // half the correction
  EXPECT_NEAR(trajectory[2].world_from_body.translation().x(), 6.0, 1e-9);
  EXPECT_NEAR(trajectory[3].world_from_body.translation().x(), 7.0, 1e-9);  // the last correction held
  ASSERT_EQ(map.size(), 3u);  // every point kept, with its fields
  EXPECT_NEAR(map.xyz[0].x(), 3.02, 1e-9);
  EXPECT_NEAR(map.xyz[1].x(), 3.03, 1e-9);
  EXPECT_NEAR(map.xyz[2].x(), 7.0, 1e-9);
  EXPECT_EQ(map.Field("intensity")[2], 3.0);
  EXPECT_EQ(map.Field("scan_index")[2], 3.0);
}

class LoopSurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ::forestinv::testing::ScratchDir();
    survey_ = *dir_ / "loop";
    pipeline::Simulate(config::ResolveSections<config::SimConfig>(
                           pipeline::FindSimPreset("paper-birch-25m"),
                           {"run.seed=3", "run.threads=2", "scene.plot_size_x_m=14", "scene.plot_size_y_m=14",
                            "platform.speed_m_s=1.0", "platform.duration_s=56", "sensor.points_per_second=40000",
                            // A receiver under the canopy: metre-level errors wandering over 5 s.
                            "gnss.enabled=true", "gnss.horizontal_noise_m=0.5", "gnss.horizontal_bias_m=0.5",
                            "gnss.bias_time_constant_s=5"}),
                       survey_, false);
    const auto t0 = std::chrono::steady_clock::now();
    result_ = new OdometryResult(Run(2));
    elapsed_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static OdometryResult Run(int threads, const config::OdometryOptions& options = config::OdometryOptions()) {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    config::InputOptions input;
    input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};  // the simulator's default
    Eigen::Isometry3d imu_from_lidar = Eigen::Isometry3d::Identity();
    imu_from_lidar.translation() = Eigen::Vector3d(0, 0, 0.1);
    auto reader = io::OpenSurvey(survey_ + "/survey.bag", input);
    return RunOdometry(*reader, options, imu_from_lidar);
  }
  static ::forestinv::testing::ScratchDir* dir_;
  static std::string survey_;
  static OdometryResult* result_;
  static double elapsed_s_;
};
::forestinv::testing::ScratchDir* LoopSurveyTest::dir_ = nullptr;
std::string LoopSurveyTest::survey_;
OdometryResult* LoopSurveyTest::result_ = nullptr;
double LoopSurveyTest::elapsed_s_ = 0;

TEST_F(LoopSurveyTest, ClosesLoopsAndMeetsTheBar) {
  const OdometryResult& r = *result_;
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  const testing::Ate front = testing::ComputeAte(r.front_end_trajectory, truth);
  const testing::Ate ate = testing::ComputeAte(r.trajectory, truth);
  size_t rejected = 0;
  for (const auto& loop : r.loops) rejected += loop.accepted ? 0 : 1;
  std::printf("loop survey: %zu scans, %.1f m, %zu keyframes, %zu loop candidates, %zu closed, %zu rejected, "
              "largest correction %.2f cm; ATE RMSE %.2f -> %.2f cm, max %.2f -> %.2f cm; %.1f s\n",
              r.trajectory.size(), r.distance_m, r.keyframes.size(), r.loops.size(), r.loops_closed, rejected,
              r.max_loop_correction_m * 100, front.rmse_m * 100, ate.rmse_m * 100, front.max_m * 100,
              ate.max_m * 100, elapsed_s_);
  EXPECT_GT(r.distance_m, 40.0);
  EXPECT_GE(r.loops_closed, 3u);
  for (const auto& loop : r.loops) {
    EXPECT_GE(r.keyframes[loop.later].stamp_ns - r.keyframes[loop.earlier].stamp_ns, int64_t{20'000'000'000});
    if (loop.accepted) {
      EXPECT_LT(loop.correction_m, 0.2) << loop.earlier << "-" << loop.later;
    }
  }
  // At most one candidate per loop_candidate_spacing_m of path (measured here
  // on the corrected keyframes, the back-end on the odometry's: 5 % margin).
  const double spacing = config::OdometryOptions().loop_candidate_spacing_m;
  ASSERT_GT(spacing, 0.0);
  for (size_t c = 1; c < r.loops.size(); ++c) {
    double path = 0;
    for (size_t k = r.loops[c - 1].later + 1; k <= r.loops[c].later; ++k) {
      path += (r.keyframes[k].world_from_body.translation() - r.keyframes[k - 1].world_from_body.translation()).norm();
    }
    EXPECT_GE(path, 0.95 * spacing) << "candidates at keyframes " << r.loops[c - 1].later << " and " << r.loops[c].later;
  }
  EXPECT_LE(ate.rmse_m, 0.02);
  EXPECT_LE(ate.max_m, 0.10);
  EXPECT_LE(ate.rmse_m, front.rmse_m + 1e-3);  // loop closure does not make it worse

  // The map, rebuilt from the corrected poses (in this test, not its own: ctest
  // runs every test in a process of its own, and each would simulate again).
  ASSERT_TRUE(r.map.HasField("scan_index"));
  r.map.CheckConsistent();
  EXPECT_GT(r.map.size(), 50000u);
  const auto& scan = r.map.Field("scan_index");
  EXPECT_EQ(*std::max_element(scan.begin(), scan.end()), double(r.trajectory.size() - 1));
}

// The simulator's world frame is the ENU frame at gnss.origin_*; the
// georeferenced trajectory is compared with the truth there, and with the
// fixes' own error.
TEST_F(LoopSurveyTest, GeoreferencesTheMapFromTheFixes) {
  const OdometryResult& r = *result_;
  ASSERT_TRUE(r.gnss.has_origin);
  ASSERT_TRUE(r.georeference.valid) << r.georeference.why_not;
  EXPECT_GT(r.gnss.observations.size(), 250u);  // 5 Hz over the 56 s
  EXPECT_FALSE(r.gnss_in_graph);
  const config::GnssSimOptions sim_gnss;  // the simulator's origin and antenna (defaults)
  const LocalTangentFrame world({sim_gnss.origin_latitude_deg, sim_gnss.origin_longitude_deg, sim_gnss.origin_altitude_m});
  const LocalTangentFrame fitted(r.gnss.origin);
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  auto georeferenced_error = [&](const OdometryResult& run) {
    double sum = 0;
    for (const auto& pose : run.trajectory) {
      const Eigen::Vector3d enu = world.EnuFromGeodetic(
          fitted.GeodeticFromEnu(run.georeference.enu_from_map * pose.world_from_body.translation()));
      sum += (enu - testing::TruthAt(truth, pose.stamp_ns).translation()).head<2>().squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(run.trajectory.size()));
  };
  double fix_sum = 0;
  const Eigen::Vector3d antenna(sim_gnss.antenna_in_body_m[0], sim_gnss.antenna_in_body_m[1],
                                sim_gnss.antenna_in_body_m[2]);
  for (const auto& obs : r.gnss.observations) {
    const Eigen::Vector3d enu = world.EnuFromGeodetic(fitted.GeodeticFromEnu(obs.enu_m));
    fix_sum += (enu - testing::TruthAt(truth, obs.stamp_ns) * antenna).head<2>().squaredNorm();
  }
  const double fixes_rms = std::sqrt(fix_sum / static_cast<double>(r.gnss.observations.size()));
  const double aligned_rms = georeferenced_error(r);
  // The odometry's antenna lever arm is left at 0 here while the simulated
  // antenna sits 0.3 m above the body: the fit absorbs it into the height.
  config::OdometryOptions in_graph;
  in_graph.gnss_in_graph = true;
  const OdometryResult fused = Run(2, in_graph);
  ASSERT_TRUE(fused.georeference.valid);
  EXPECT_TRUE(fused.gnss_in_graph);
  const testing::Ate ate = testing::ComputeAte(r.trajectory, truth);
  const testing::Ate fused_ate = testing::ComputeAte(fused.trajectory, truth);
  std::printf("GNSS: %zu fixes, horizontal error RMS %.3f m; georeferenced trajectory %.3f m (fixes in the graph: "
              "%.3f m); ATE %.2f cm (fixes in the graph: %.2f cm)\n",
              r.gnss.observations.size(), fixes_rms, aligned_rms, georeferenced_error(fused), ate.rmse_m * 100,
              fused_ate.rmse_m * 100);
  EXPECT_LT(aligned_rms, 0.7 * fixes_rms);  // the fixes' errors average down
  EXPECT_LT(aligned_rms, 0.5);
  EXPECT_LE(fused_ate.rmse_m, ate.rmse_m + 0.003);  // the scaled fixes do not bend the trajectory
}

TEST_F(LoopSurveyTest, SameResultOnOneThread) {
  const OdometryResult one = Run(1);
  ASSERT_EQ(one.trajectory.size(), result_->trajectory.size());
  EXPECT_EQ(one.loops_closed, result_->loops_closed);
  for (size_t i = 0; i < one.trajectory.size(); ++i) {
    EXPECT_TRUE(one.trajectory[i].world_from_body.isApprox(result_->trajectory[i].world_from_body, 0)) << i;
  }
  EXPECT_EQ(one.map.size(), result_->map.size());
}

}  // namespace
}  // namespace forestinv::odometry
