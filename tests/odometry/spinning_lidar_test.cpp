// The odometry on a spinning LiDAR: the backpack-vlp16-transect scenario
// (a walker with a VLP-16 on an 80 m open transect through a conifer stand,
// so no loop closes and the front-end's drift shows), as a stand-in for the
// open VLP-16 backpack transect of issue 4's drift bar (≤ 0.5 % of the
// distance), which needs real data not in ../shared/data. Measured
// 2026-12-24: end-point drift with the first poses superposed 0.34 % (24.9 cm
// over 72 m, 19 cm of it in the first 3 m, while the walker sets off), ATE
// RMSE 3.9 cm, RPE 0.18 % over 10 m; before plane_min_spread 0.36 %, 5.2 cm,
// 0.23 %.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstdio>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/odometry/lidar_inertial_odometry.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "odometry/trajectory_alignment.hpp"
#include "support/test_support.hpp"

namespace forestinv::odometry {
namespace {

TEST(SpinningLidarTransect, DriftStaysUnderHalfAPercentOfTheDistance) {
  ::forestinv::testing::ScratchDir dir;
  const std::string survey = dir / "vlp16";
  pipeline::Simulate(config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset("backpack-vlp16-transect"),
                                                                {"run.threads=2", "run.write_truth_map=false"}),
                     survey, false);
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, 2);
  config::InputOptions input;
  input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.25, 0, 0, 0, 1};  // the preset's
  auto reader = io::OpenSurvey(survey + "/survey.bag", input);
  EXPECT_EQ(reader->Summary().point_time_convention.rfind("velodyne", 0), 0u) << reader->Summary().point_time_convention;
  Eigen::Isometry3d imu_from_lidar = Eigen::Isometry3d::Identity();
  imu_from_lidar.translation() = Eigen::Vector3d(0, 0, 0.25);
  config::OdometryOptions options;
  // As configs/velodyne_vlp16.json (`--sensor vlp16`) sets them.
  options.plane_min_spread = 0.1;
  options.map_dense_radius_m = 0;
  const OdometryResult r = RunOdometry(*reader, options, imu_from_lidar);
  const auto truth = io::ReadTum(survey + "/trajectory.tum");
  const testing::Ate ate = testing::ComputeAte(r.trajectory, truth);
  double distance = 0;
  for (size_t i = 1; i < truth.size(); ++i) {
    distance += (truth[i].world_from_body.translation() - truth[i - 1].world_from_body.translation()).norm();
  }
  std::printf("VLP-16 transect: %zu scans, %.1f m; drift %.1f cm (%.2f %% of the distance), ATE RMSE %.2f cm "
              "(max %.2f), loops %zu\n",
              r.trajectory.size(), distance, ate.first_pose_aligned_max_m * 100,
              100 * ate.first_pose_aligned_max_m / distance, ate.rmse_m * 100, ate.max_m * 100, r.loops_closed);
  EXPECT_GT(distance, 70.0);
  EXPECT_EQ(r.loops_closed, 0u);  // an open transect: the front-end alone
  EXPECT_LE(ate.first_pose_aligned_max_m, 0.005 * distance);
  EXPECT_LE(ate.rmse_m, 0.06);
}

}  // namespace
}  // namespace forestinv::odometry
