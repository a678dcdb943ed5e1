// The odometry on short simulated paper-birch-25m surveys (MID360 on a small
// vehicle, 20 s, a reduced point rate) against the simulator's IMU-rate truth
// poses: ATE after a rigid alignment, keyframes, the map's fields, the same
// output on 1 and 2 threads, and robustness — a clear error for a log that
// starts moving, a 2 s IMU dropout survived, a 20 ms IMU–LiDAR time offset
// detected (and not reported when there is none), a log without IMU run
// LiDAR-only.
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

bool Mentions(const std::vector<std::string>& warnings, const std::string& text) {
  for (const auto& w : warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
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

// max_registration_points: no scan registers or maps more than the cap, the
// registration map is smaller, and the trajectory still meets the bar.
TEST_F(OdometrySurveyTest, ACapOnRegisteredPointsBoundsEachScan) {
  const config::InputOptions input = SimInput();
  config::OdometryOptions options;
  options.max_registration_points = 1500;
  auto reader = io::OpenSurvey(survey_ + "/survey.bag", input);
  const OdometryResult capped = RunOdometry(*reader, options, ImuFromLidar(input));
  size_t at_cap = 0;
  for (const auto& d : capped.diagnostics) {
    ASSERT_LE(d.registered_points, 1500u) << d.scan_index;
    if (d.registered_points == 1500u) ++at_cap;
  }
  EXPECT_GT(at_cap, capped.diagnostics.size() / 2);
  ASSERT_FALSE(result_->diagnostics.empty());
  EXPECT_LT(capped.diagnostics.back().map_points, result_->diagnostics.back().map_points);
  const testing::Ate ate = testing::ComputeAte(capped.trajectory, io::ReadTum(survey_ + "/trajectory.tum"));
  std::printf("capped at 1500 points: ATE RMSE %.2f cm, max %.2f cm, registration map %zu points (uncapped %zu)\n",
              ate.rmse_m * 100, ate.max_m * 100, capped.diagnostics.back().map_points,
              result_->diagnostics.back().map_points);
  EXPECT_LE(ate.rmse_m, 0.02);
  EXPECT_LE(ate.max_m, 0.10);
}

// map_dense_radius_m (on by default): points whose neighbourhood is mapped
// densely already are not added, so the registration map is smaller than
// with every point added to its voxel (0), and the trajectory as good.
TEST_F(OdometrySurveyTest, DenselyMappedNeighbourhoodsAddNoPoints) {
  const config::InputOptions input = SimInput();
  config::OdometryOptions options;
  ASSERT_GT(options.map_dense_radius_m, options.map_voxel_m);
  options.map_dense_radius_m = 0;
  auto reader = io::OpenSurvey(survey_ + "/survey.bag", input);
  const OdometryResult every = RunOdometry(*reader, options, ImuFromLidar(input));
  ASSERT_FALSE(result_->diagnostics.empty());
  ASSERT_FALSE(every.diagnostics.empty());
  const size_t dense = result_->diagnostics.back().map_points, all = every.diagnostics.back().map_points;
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  const testing::Ate ate_dense = testing::ComputeAte(result_->trajectory, truth);
  const testing::Ate ate_all = testing::ComputeAte(every.trajectory, truth);
  std::printf("registration map %zu points (every point offered: %zu); ATE RMSE %.2f cm (%.2f cm)\n", dense, all,
              ate_dense.rmse_m * 100, ate_all.rmse_m * 100);
  EXPECT_LT(double(dense), 0.95 * double(all));  // 0.90 on this 20 s survey; more the longer it runs
  EXPECT_LE(ate_dense.rmse_m, ate_all.rmse_m + 0.002);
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

// A reader that edits the log as it is read: drops IMU samples in a window,
// drops the IMU altogether (and its topic), or shifts the LiDAR stamps.
class EditedLog final : public io::SurveyReader {
 public:
  explicit EditedLog(std::unique_ptr<io::SurveyReader> inner) : inner_(std::move(inner)), summary_(inner_->Summary()) {}
  const io::LogSummary& Summary() const override { return summary_; }
  const io::ReadStats& Stats() const override { return inner_->Stats(); }
  bool Next(io::LogMessage* message) override {
    while (inner_->Next(message)) {
      if (message->kind == io::LogMessage::Kind::kImu) {
        if (no_imu_) continue;
        const double t_s = (message->stamp_ns - summary_.start_ns) * 1e-9;
        if (t_s >= drop_from_s_ && t_s < drop_to_s_) continue;
      } else if (message->kind == io::LogMessage::Kind::kScan) {
        message->stamp_ns += lidar_shift_ns_;
        message->scan.stamp_ns += lidar_shift_ns_;
      }
      return true;
    }
    return false;
  }
  void DropImu(double from_s, double to_s) {
    drop_from_s_ = from_s;
    drop_to_s_ = to_s;
  }
  void RemoveImu() {
    no_imu_ = true;
    summary_.imu_topic.clear();
  }
  void ShiftLidar(double seconds) { lidar_shift_ns_ = static_cast<int64_t>(seconds * 1e9); }

 private:
  std::unique_ptr<io::SurveyReader> inner_;
  io::LogSummary summary_;
  double drop_from_s_ = 0, drop_to_s_ = 0;
  bool no_imu_ = false;
  int64_t lidar_shift_ns_ = 0;
};

// Two seconds without IMU in mid-drive (bumps, a turn): the filter coasts at
// constant velocity with a growing covariance and registration carries it.
TEST_F(OdometrySurveyTest, SurvivesATwoSecondImuDropout) {
  const config::InputOptions input = SimInput();
  EditedLog reader(io::OpenSurvey(survey_ + "/survey.bag", input));
  reader.DropImu(9.0, 11.0);
  const OdometryResult r = RunOdometry(reader, config::OdometryOptions(), ImuFromLidar(input));
  const testing::Ate ate = testing::ComputeAte(r.trajectory, io::ReadTum(survey_ + "/trajectory.tum"));
  std::printf("IMU dropout 9-11 s: ATE RMSE %.2f cm, max %.2f cm (no dropout: %.2f cm)\n", ate.rmse_m * 100,
              ate.max_m * 100, testing::ComputeAte(result_->trajectory, io::ReadTum(survey_ + "/trajectory.tum")).rmse_m * 100);
  EXPECT_EQ(r.trajectory.size(), result_->trajectory.size());
  EXPECT_GE(r.longest_imu_gap_s, 1.9);
  EXPECT_TRUE(Mentions(r.warnings, "IMU stream has a gap")) << ::testing::PrintToString(r.warnings);
  EXPECT_LE(ate.rmse_m, 0.03);
  EXPECT_LE(ate.max_m, 0.10);
}

// The LiDAR stamps 20 ms behind the IMU's clock and not configured: the
// check finds the offset and says which option to change; the log as
// simulated (offset 0, or configured correctly) raises no warning.
TEST_F(OdometrySurveyTest, DetectsAnUnconfiguredTwentyMillisecondTimeOffset) {
  const config::InputOptions input = SimInput();
  EditedLog reader(io::OpenSurvey(survey_ + "/survey.bag", input));
  reader.ShiftLidar(-0.020);  // LiDAR clock = IMU clock - 20 ms
  const OdometryResult r = RunOdometry(reader, config::OdometryOptions(), ImuFromLidar(input));
  std::printf("time offset: 20 ms unconfigured -> estimate %.1f ms (misfit %.2f -> %.2f mrad); configured -> %.1f ms\n",
              r.time_offset.offset_s * 1e3, r.time_offset.rms_at_zero_rad * 1e3, r.time_offset.rms_at_offset_rad * 1e3,
              result_->time_offset.offset_s * 1e3);
  ASSERT_TRUE(r.time_offset.valid);
  // Shrunk towards zero by the filter's trust in the gyro, but clearly there.
  EXPECT_GE(r.time_offset.offset_s, 0.007);
  EXPECT_LE(r.time_offset.offset_s, 0.025);
  EXPECT_TRUE(Mentions(r.warnings, "input.lidar_time_offset_s")) << ::testing::PrintToString(r.warnings);
  ASSERT_TRUE(result_->time_offset.valid);
  EXPECT_LT(std::abs(result_->time_offset.offset_s), 0.003);
  EXPECT_FALSE(Mentions(result_->warnings, "time offset")) << ::testing::PrintToString(result_->warnings);
}

// No IMU topic: constant-velocity prediction, LiDAR only. The map frame is
// the first scan's body frame, which the rigid alignment absorbs.
TEST_F(OdometrySurveyTest, RunsLidarOnlyWithoutImu) {
  const config::InputOptions input = SimInput();
  EditedLog reader(io::OpenSurvey(survey_ + "/survey.bag", input));
  reader.RemoveImu();
  const OdometryResult r = RunOdometry(reader, config::OdometryOptions(), ImuFromLidar(input));
  const testing::Ate ate = testing::ComputeAte(r.trajectory, io::ReadTum(survey_ + "/trajectory.tum"));
  std::printf("LiDAR-only: %zu scans, ATE RMSE %.2f cm, max %.2f cm, rotation RMSE %.3f deg\n", r.trajectory.size(),
              ate.rmse_m * 100, ate.max_m * 100, ate.rotation_rmse_deg);
  EXPECT_TRUE(r.lidar_only);
  EXPECT_TRUE(Mentions(r.warnings, "LiDAR-only")) << ::testing::PrintToString(r.warnings);
  EXPECT_GE(r.trajectory.size(), result_->trajectory.size());
  EXPECT_GT(r.distance_m, 5.0);
  EXPECT_LE(ate.rmse_m, 0.05);
  EXPECT_LE(ate.max_m, 0.15);
}

}  // namespace
}  // namespace forestinv::odometry
