// The odometry on short simulated paper-birch-25m surveys (MID360 on a small
// vehicle, 20 s, a reduced point rate) against the simulator's IMU-rate truth
// poses: ATE after a rigid alignment, keyframes, the map's fields, the same
// output on 1 and 2 threads, and a clear error for a log that starts moving.
#include "forestinv/odometry/lidar_inertial_odometry.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>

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
  return RunOdometry(*reader, config::OdometryOptions(), ImuFromLidar(input));
}

class OdometrySurveyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ::forestinv::testing::ScratchDir();
    survey_ = SimulateSurvey(*dir_, "loop", {});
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
  ASSERT_GE(r.trajectory.size(), 190u);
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

// A reader that starts a log late: as if the recording began mid-drive.
class LateStart final : public io::SurveyReader {
 public:
  LateStart(std::unique_ptr<io::SurveyReader> inner, double skip_s) : inner_(std::move(inner)) {
    skip_until_ns_ = inner_->Summary().start_ns + static_cast<int64_t>(skip_s * 1e9);
  }
  const io::LogSummary& Summary() const override { return inner_->Summary(); }
  const io::ReadStats& Stats() const override { return inner_->Stats(); }
  bool Next(io::LogMessage* message) override {
    while (inner_->Next(message)) {
      if (message->stamp_ns >= skip_until_ns_) return true;
    }
    return false;
  }

 private:
  std::unique_ptr<io::SurveyReader> inner_;
  int64_t skip_until_ns_ = 0;
};

// A log that starts while the vehicle drives over bumps: no attitude can be
// found from gravity, and the error says why.
TEST_F(OdometrySurveyTest, ALogThatStartsMovingIsAClearError) {
  const config::InputOptions input = SimInput();
  LateStart reader(io::OpenSurvey(survey_ + "/survey.bag", input), 8.0);
  try {
    RunOdometry(reader, config::OdometryOptions(), ImuFromLidar(input));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("starts moving"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::odometry
