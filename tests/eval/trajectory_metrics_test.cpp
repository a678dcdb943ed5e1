#include "forestinv/eval/trajectory_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

constexpr int64_t kSecond = 1'000'000'000;

TimedPose Pose(int64_t stamp_ns, const Eigen::Vector3d& t, double yaw_rad = 0) {
  TimedPose p;
  p.stamp_ns = stamp_ns;
  p.world_from_body = Eigen::Translation3d(t) * Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
  return p;
}

double Yaw(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

// 101 poses, 1 s and 1 m apart along x.
std::vector<TimedPose> StraightLine() {
  std::vector<TimedPose> poses;
  for (int k = 0; k <= 100; ++k) poses.push_back(Pose(k * kSecond, Eigen::Vector3d(k, 0, 0)));
  return poses;
}

// A 20 m circle with a gentle climb and a yaw following the path, 10 Hz.
std::vector<TimedPose> Loop(int n) {
  std::vector<TimedPose> poses;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    poses.push_back(Pose(k * kSecond / 10,
                         Eigen::Vector3d(20 * std::cos(a), 20 * std::sin(a), 0.5 * std::sin(3 * a)),
                         a + M_PI / 2));
  }
  return poses;
}

TEST(TrajectoryMetricsTest, ErrorStatsLikeNumpy) {
  const ErrorStats even = ComputeErrorStats({3, 1, 4, 2});
  EXPECT_EQ(even.count, 4u);
  EXPECT_DOUBLE_EQ(even.mean, 2.5);
  EXPECT_DOUBLE_EQ(even.median, 2.5);
  EXPECT_DOUBLE_EQ(even.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(even.stddev, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(even.min, 1);
  EXPECT_DOUBLE_EQ(even.max, 4);
  EXPECT_DOUBLE_EQ(ComputeErrorStats({5, 1, 3}).median, 3);
  EXPECT_TRUE(std::isnan(ComputeErrorStats({}).rmse));
}

TEST(TrajectoryMetricsTest, AssociationInterpolatesAndRespectsTheGap) {
  const std::vector<TimedPose> truth = {Pose(0, {0, 0, 0}, 0), Pose(kSecond, {1, 0, 0}, M_PI / 2),
                                        Pose(3 * kSecond, {3, 0, 0}, M_PI / 2)};
  const std::vector<TimedPose> est = {
      Pose(-kSecond, Eigen::Vector3d::Zero()), Pose(kSecond / 2, Eigen::Vector3d::Zero()),
      Pose(kSecond, Eigen::Vector3d::Zero()), Pose(2 * kSecond, Eigen::Vector3d::Zero()),
      Pose(4 * kSecond, Eigen::Vector3d::Zero())};
  auto pairs = AssociateByTime(est, truth, kSecond);
  ASSERT_EQ(pairs.size(), 2u);  // before the start, in a 2 s gap and after the end: dropped
  EXPECT_EQ(pairs[0].stamp_ns, kSecond / 2);
  EXPECT_TRUE(pairs[0].truth.translation().isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_NEAR(Yaw(pairs[0].truth), M_PI / 4, 1e-12);  // slerp halfway
  EXPECT_NEAR(Yaw(pairs[1].truth), M_PI / 2, 1e-12);  // exact stamp
  pairs = AssociateByTime(est, truth, 2 * kSecond);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_TRUE(pairs[2].truth.translation().isApprox(Eigen::Vector3d(2, 0, 0)));
}

TEST(TrajectoryMetricsTest, UmeyamaRecoversAKnownSimilarity) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 5);
  Eigen::Isometry3d t =
      Eigen::Translation3d(4, -2, 1) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  std::vector<Eigen::Vector3d> x, y;
  for (int k = 0; k < 20; ++k) {
    x.emplace_back(g(rng), g(rng), g(rng));
    y.push_back(t * (1.5 * x.back()));
  }
  const Similarity s = AlignUmeyama(x, y, true);
  EXPECT_NEAR(s.scale, 1.5, 1e-12);
  EXPECT_TRUE(s.truth_from_estimate.matrix().isApprox(t.matrix(), 1e-12));
  const Similarity rigid = AlignUmeyama(x, y, false);
  EXPECT_DOUBLE_EQ(rigid.scale, 1.0);
  EXPECT_NEAR(rigid.truth_from_estimate.linear().determinant(), 1.0, 1e-12);
  EXPECT_THROW(AlignUmeyama({x[0], x[0], x[0]}, {y[0], y[1], y[2]}, false), Error);
  EXPECT_THROW(AlignUmeyama({x[0], x[1]}, {y[0], y[1]}, false), Error);
}

TEST(TrajectoryMetricsTest, AteOfATransformedNoisyCopy) {
  const std::vector<TimedPose> truth = Loop(2000);
  const Eigen::Isometry3d estimate_from_truth =
      Eigen::Translation3d(100, 50, -3) * Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.1, 0.2, 1).normalized());
  std::mt19937 rng(9);
  const double sigma_m = 0.02;
  std::normal_distribution<double> noise(0, sigma_m);
  std::vector<TimedPose> est, exact;
  for (const TimedPose& p : truth) {
    TimedPose e = p;
    e.world_from_body = estimate_from_truth * p.world_from_body;
    exact.push_back(e);
    e.world_from_body.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.push_back(e);
  }
  // Without noise: a perfect fit, the transform recovered, no relative error.
  TrajectoryMetrics m = EvaluateTrajectory(exact, truth);
  EXPECT_EQ(m.num_associated, 2000u);
  EXPECT_LT(m.ate_translation_m.max, 1e-9);
  EXPECT_LT(m.ate_rotation_deg.max, 1e-6);
  EXPECT_TRUE(
      m.alignment.truth_from_estimate.matrix().isApprox(estimate_from_truth.inverse().matrix(), 1e-9));
  EXPECT_LT(m.rpe_translation_m.max, 1e-9);
  EXPECT_NEAR(m.path_length_m, 2 * M_PI * 20, 0.5);
  // Isotropic noise σ per axis: the 3-D error's RMS is σ√3 (2000 samples: ±2 %).
  m = EvaluateTrajectory(est, truth);
  EXPECT_NEAR(m.ate_translation_m.rmse, sigma_m * std::sqrt(3.0), 0.03 * sigma_m * std::sqrt(3.0));
  EXPECT_LT(m.ate_translation_m.mean, m.ate_translation_m.rmse);
  EXPECT_GT(m.ate_translation_m.max, 2 * m.ate_translation_m.rmse);
  // Only positions were disturbed: the rotation error is the alignment's own
  // error, ~2 cm / (20 m · √2000) rad.
  EXPECT_LT(m.ate_rotation_deg.max, 0.01);
  // Unaligned, the error is the transform itself.
  TrajectoryEvalOptions o;
  o.align = false;
  EXPECT_GT(EvaluateTrajectory(est, truth, o).ate_translation_m.min, 50);
}

TEST(TrajectoryMetricsTest, RpeOfScaleDriftIsThePercentage) {
  const std::vector<TimedPose> truth = StraightLine();
  std::vector<TimedPose> est;
  for (const TimedPose& p : truth) est.push_back(Pose(p.stamp_ns, 1.01 * p.world_from_body.translation()));
  TrajectoryMetrics m = EvaluateTrajectory(est, truth);
  EXPECT_EQ(m.rpe_segments, 91u);  // starts 0..90, each ending 10 poses later
  EXPECT_NEAR(m.rpe_translation_pct, 1.0, 1e-9);
  EXPECT_NEAR(m.rpe_translation_m.mean, 0.1, 1e-9);
  EXPECT_NEAR(m.rpe_rotation_deg_per_100m, 0.0, 1e-9);
  TrajectoryEvalOptions o;
  o.align_scale = true;  // Sim(3) takes the scale error out
  m = EvaluateTrajectory(est, truth, o);
  EXPECT_NEAR(m.alignment.scale, 1 / 1.01, 1e-12);
  EXPECT_LT(m.rpe_translation_pct, 1e-9);
  EXPECT_LT(m.ate_translation_m.max, 1e-9);
  o.align_scale = false;
  o.rpe_segment_m = 200;  // longer than the path
  m = EvaluateTrajectory(est, truth, o);
  EXPECT_EQ(m.rpe_segments, 0u);
  EXPECT_TRUE(std::isnan(m.rpe_translation_pct));
}

TEST(TrajectoryMetricsTest, RpeOfHeadingDriftIsDegreesPer100m) {
  const std::vector<TimedPose> truth = StraightLine();
  std::vector<TimedPose> est;
  const double drift_rad_per_m = (1.0 / 100) * M_PI / 180;  // 1° per 100 m
  for (const TimedPose& p : truth) {
    est.push_back(Pose(p.stamp_ns, p.world_from_body.translation(),
                       drift_rad_per_m * p.world_from_body.translation().x()));
  }
  const TrajectoryMetrics m = EvaluateTrajectory(est, truth);
  EXPECT_NEAR(m.rpe_rotation_deg_per_100m, 1.0, 1e-9);
}

TEST(TrajectoryMetricsTest, TooFewPosesInTheTruthSpanIsAnError) {
  const std::vector<TimedPose> truth = StraightLine();
  std::vector<TimedPose> est;
  for (const TimedPose& p : truth) est.push_back(Pose(p.stamp_ns + 1000 * kSecond, Eigen::Vector3d::Zero()));
  try {
    EvaluateTrajectory(est, truth);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0 of 101"), std::string::npos) << e.what();
  }
  TrajectoryEvalOptions o;
  o.rpe_segment_m = 0;
  EXPECT_THROW(EvaluateTrajectory(truth, truth, o), Error);
}

}  // namespace
}  // namespace forestinv::eval
