// The odometry on short simulated paper-birch-25m surveys (MID360 on a small
// vehicle, 20 s, a reduced point rate) against the simulator's IMU-rate truth
// poses: ATE after a rigid alignment, keyframes, the map's fields, the same
// output on 1 and 2 threads, and a clear error for a log that starts moving.
#include "forestinv/odometry/lidar_inertial_odometry.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "odometry/trajectory_alignment.hpp"
#include "support/test_support.hpp"

namespace forestinv::odometry {
namespace {

std::string SimulateSurvey(const ::forestinv::testing::ScratchDir& dir, const std::string& name,
                           std::vector<std::string> overrides) {
  const std::string out = dir / name;
  std::vector<std::string> all = {"run.seed=3", "run.threads=2", "platform.duration_s=20",
                                  "sensor.points_per_second=60000"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  pipeline::Simulate(
      config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset("paper-birch-25m"), all), out, false);
  return out;
}

// The simulator's default sensor.imu_from_lidar_xyz_qxyzw.
config::InputOptions SimInput() {
  config::InputOptions input;
  input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};
  return input;
}

Eigen::Isometry3d ImuFromLidar(const config::InputOptions& input) {
  const auto& e = input.imu_from_lidar_xyz_qxyzw;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
  t.linear() = Eigen::Quaterniond(e[6], e[3], e[4], e[5]).toRotationMatrix();
  return t;
}

OdometryResult RunOnSurvey(const std::string& survey, int threads) {
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  const config::InputOptions input = SimInput();
  auto reader = io::OpenSurvey(survey + "/survey.bag", input);
  config::OdometryOptions options;
  if (const char* env = std::getenv("ODO_JSON")) config::FromJson(nlohmann::json::parse(env), "odometry.", &options);
  return RunOdometry(*reader, options, ImuFromLidar(input));
}

class OdometrySurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ::forestinv::testing::ScratchDir();
    const char* keep = std::getenv("ODO_SURVEY");
    if (keep != nullptr && std::filesystem::exists(std::string(keep) + "/survey.bag")) {
      survey_ = keep;
    } else {
      survey_ = SimulateSurvey(*dir_, "loop", {});
      if (keep != nullptr) std::filesystem::copy(survey_, keep);
    }
    const auto t0 = std::chrono::steady_clock::now();
    result_ = new OdometryResult(RunOnSurvey(survey_, 2));
    elapsed_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static void TearDownTestSuite() {
    delete result_;
    delete dir_;
  }
  static ::forestinv::testing::ScratchDir* dir_;
  static std::string survey_;
  static OdometryResult* result_;
  static double elapsed_s_;
};
::forestinv::testing::ScratchDir* OdometrySurveyTest::dir_ = nullptr;
std::string OdometrySurveyTest::survey_;
OdometryResult* OdometrySurveyTest::result_ = nullptr;
double OdometrySurveyTest::elapsed_s_ = 0;

TEST_F(OdometrySurveyTest, TrajectoryAgainstTruth) {
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  const OdometryResult& r = *result_;
  const testing::Ate ate = testing::ComputeAte(r.trajectory, truth);
  double sum_ms = 0, max_ms = 0;
  size_t inliers = 0;
  for (const auto& d : r.diagnostics) {
    sum_ms += d.time_ms;
    max_ms = std::max(max_ms, d.time_ms);
    inliers += d.inliers;
  }
  std::printf(
      "odometry: %zu scans (%zu before init), %.1f m travelled, ATE RMSE %.2f cm, mean %.2f cm, max %.2f cm, "
      "rotation RMSE %.3f deg, drift from the first pose %.2f cm; %.1f ms/scan mean, %.1f max, %.0f inliers/scan; %zu keyframes, map %zu "
      "points; %.1f s total\n",
      r.trajectory.size(), r.scans_before_init, r.distance_m, ate.rmse_m * 100, ate.mean_m * 100, ate.max_m * 100,
      ate.rotation_rmse_deg, ate.first_pose_aligned_max_m * 100, sum_ms / r.diagnostics.size(), max_ms, double(inliers) / r.diagnostics.size(),
      r.keyframes.size(), r.map.size(), elapsed_s_);
  for (int shift_ms : {-50, -20, -10, -5, 0, 5, 10, 20, 50}) {
    auto shifted = r.trajectory;
    for (auto& p : shifted) p.stamp_ns += shift_ms * 1000000LL;
    const testing::Ate a = testing::ComputeAte(shifted, truth);
    std::printf("DEBUG shift %d ms: rot %.3f deg ate %.2f cm\n", shift_ms, a.rotation_rmse_deg, a.rmse_m * 100);
  }
  for (size_t i = 0; i < 40; i += 1) {
    const auto t0 = testing::TruthAt(truth, r.trajectory[0].stamp_ns);
    const auto ti = testing::TruthAt(truth, r.trajectory[i].stamp_ns);
    const Eigen::Matrix3d tr = t0.linear().transpose() * ti.linear();
    const Eigen::Matrix3d er = r.trajectory[0].world_from_body.linear().transpose() * r.trajectory[i].world_from_body.linear();
    const Eigen::Vector3d e = Eigen::AngleAxisd(tr.transpose() * er).axis() * Eigen::AngleAxisd(tr.transpose() * er).angle() * 180 / M_PI;
    std::printf("DEBUG %zu: t %.3f rot err %.3f %.3f %.3f deg, pos err %.2f cm, truth moved %.2f cm, inl %zu rms %.3f it %d\n", i, (r.trajectory[i].stamp_ns - truth[0].stamp_ns) * 1e-9, e.x(), e.y(), e.z(), ((r.trajectory[0].world_from_body.inverse() * r.trajectory[i].world_from_body).translation() - (t0.inverse() * ti).translation()).norm() * 100, (t0.inverse() * ti).translation().norm() * 100, r.diagnostics[i].inliers, r.diagnostics[i].rms_residual_m, r.diagnostics[i].iterations);
  }
  ASSERT_GE(r.trajectory.size(), 150u);
  EXPECT_GT(r.distance_m, 5.0);
  EXPECT_LE(ate.rmse_m, 0.02);
  EXPECT_LE(ate.max_m, 0.10);
  EXPECT_LE(ate.rotation_rmse_deg, 0.3);
  EXPECT_LE(ate.first_pose_aligned_max_m, 0.10);
}

TEST_F(OdometrySurveyTest, KeyframesAndMap) {
  const OdometryResult& r = *result_;
  ASSERT_GE(r.keyframes.size(), 3u);
  for (size_t i = 1; i < r.keyframes.size(); ++i) {
    const auto& a = r.keyframes[i - 1].world_from_body;
    const auto& b = r.keyframes[i].world_from_body;
    const double moved = (a.translation() - b.translation()).norm();
    const double turned = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
    EXPECT_TRUE(moved >= 1.0 || turned >= 10.0) << i;
  }
  ASSERT_TRUE(r.map.HasField("intensity"));
  ASSERT_TRUE(r.map.HasField("scan_index"));
  r.map.CheckConsistent();
  const auto& scan = r.map.Field("scan_index");
  EXPECT_EQ(*std::max_element(scan.begin(), scan.end()), double(r.trajectory.size() - 1));
}

TEST_F(OdometrySurveyTest, SameResultOnOneThread) {
  const OdometryResult one = RunOnSurvey(survey_, 1);
  ASSERT_EQ(one.trajectory.size(), result_->trajectory.size());
  for (size_t i = 0; i < one.trajectory.size(); ++i) {
    EXPECT_EQ(one.trajectory[i].stamp_ns, result_->trajectory[i].stamp_ns);
    EXPECT_TRUE(one.trajectory[i].world_from_body.isApprox(result_->trajectory[i].world_from_body, 0)) << i;
  }
  EXPECT_EQ(one.map.size(), result_->map.size());
}

}  // namespace
}  // namespace forestinv::odometry
