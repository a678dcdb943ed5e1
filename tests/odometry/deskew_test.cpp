// Deskew: points measured by a LiDAR moving and turning during its sweep,
// each at its own time, come back to where a LiDAR standing at the end pose
// would have seen them.
#include "forestinv/odometry/deskew.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {
namespace {

TEST(Deskew, PointsMoveToTheEndOfTheSweep) {
  // Constant velocity, acceleration and turn rate from t = 0: one pose sample describes it exactly.
  PoseSample s;
  s.stamp_ns = 0;
  s.world_from_body = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.position_m = Eigen::Vector3d(1, 2, 0.5);
  s.velocity_m_s = Eigen::Vector3d(1.0, 0.2, 0);
  s.rates.omega_body_rad_s = Eigen::Vector3d(0.1, -0.05, 1.2);
  s.rates.accel_world_m_s2 = Eigen::Vector3d(0.3, 0, 0);
  const std::vector<PoseSample> samples{s};
  Eigen::Isometry3d imu_from_lidar = Eigen::Isometry3d::Identity();
  imu_from_lidar.translation() = Eigen::Vector3d(0.05, 0, 0.1);
  imu_from_lidar.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix();

  const int64_t scan_stamp = 50'000'000, end = scan_stamp + 100'000'000;
  auto pose_at = [&](int64_t t) {
    const double dt = t * 1e-9;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = s.world_from_body * ExpSO3(s.rates.omega_body_rad_s * dt);
    p.translation() = s.position_m + s.velocity_m_s * dt + 0.5 * s.rates.accel_world_m_s2 * dt * dt;
    return p;
  };
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-10, 10);
  Scan scan;
  scan.stamp_ns = scan_stamp;
  auto& offsets = scan.cloud.AddField(fields::kTimeOffsetNs, FieldType::kInt32);
  std::vector<Eigen::Vector3d> world;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d w(u(rng), u(rng), u(rng));
    const int64_t offset = int64_t{i} * 200'000;  // 0 … 100 ms
    world.push_back(w);
    scan.cloud.xyz.push_back((pose_at(scan_stamp + offset) * imu_from_lidar).inverse() * w);
    offsets.push_back(static_cast<double>(offset));
  }
  EXPECT_EQ(ScanEndStamp(scan), scan_stamp + 499 * 200'000);
  const auto body = DeskewScan(scan, samples, imu_from_lidar, end);
  const Eigen::Isometry3d end_pose = pose_at(end);
  double worst = 0;
  for (size_t i = 0; i < world.size(); ++i) worst = std::max(worst, (end_pose * body[i] - world[i]).norm());
  EXPECT_LT(worst, 1e-9);

  // Without the per-point times the same points are off by the motion (a check the test can fail).
  Scan no_time = scan;
  no_time.cloud.RemoveField(fields::kTimeOffsetNs);
  const auto skewed = DeskewScan(no_time, samples, imu_from_lidar, end);
  double worst_skewed = 0;
  for (size_t i = 0; i < world.size(); ++i) worst_skewed = std::max(worst_skewed, (end_pose * skewed[i] - world[i]).norm());
  EXPECT_GT(worst_skewed, 0.1);
}

// Several IMU samples over the sweep, points in and out of time order and
// some before the first sample: each lands where its own sample's pose puts it
// (BodyPoseAt), seen from the end pose.
TEST(Deskew, EachPointTakesItsOwnSamplesPose) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<PoseSample> samples;
  for (int k = 0; k < 21; ++k) {
    PoseSample s;
    s.stamp_ns = 10'000'000 + int64_t{k} * 5'000'000;
    s.world_from_body = ExpSO3(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    s.position_m = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
    s.velocity_m_s = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.rates.omega_body_rad_s = Eigen::Vector3d(u(rng), u(rng), u(rng)) * (k % 2 == 0 ? 3.0 : 0.001);
    s.rates.accel_world_m_s2 = Eigen::Vector3d(u(rng), u(rng), u(rng));
    samples.push_back(s);
  }
  Eigen::Isometry3d imu_from_lidar = Eigen::Isometry3d::Identity();
  imu_from_lidar.translation() = Eigen::Vector3d(0.05, -0.02, 0.1);
  imu_from_lidar.linear() = ExpSO3(Eigen::Vector3d(0.1, 0.2, -0.3));
  Scan scan;
  scan.stamp_ns = 0;
  auto& offsets = scan.cloud.AddField(fields::kTimeOffsetNs, FieldType::kInt32);
  std::uniform_int_distribution<int64_t> when(0, 120'000'000);  // 0-10 ms precede the first sample
  for (int i = 0; i < 3000; ++i) {
    scan.cloud.xyz.push_back(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 30);
    offsets.push_back(static_cast<double>(i < 2000 ? int64_t{i} * 60'000 : when(rng)));
  }
  const int64_t end = 110'000'000;
  const auto body = DeskewScan(scan, samples, imu_from_lidar, end);
  const Eigen::Isometry3d end_from_world = BodyPoseAt(samples, end).inverse();
  double worst = 0;
  for (size_t i = 0; i < body.size(); ++i) {
    const int64_t t = static_cast<int64_t>(offsets[i]);
    const Eigen::Vector3d expected = end_from_world * (BodyPoseAt(samples, t) * (imu_from_lidar * scan.cloud.xyz[i]));
    worst = std::max(worst, (body[i] - expected).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Deskew, BodyPoseAtPicksTheSampleBefore) {
  PoseSample a, b;
  a.stamp_ns = 0;
  a.velocity_m_s = Eigen::Vector3d(1, 0, 0);
  b.stamp_ns = 1'000'000'000;
  b.position_m = Eigen::Vector3d(5, 0, 0);
  const std::vector<PoseSample> samples{a, b};
  EXPECT_NEAR(BodyPoseAt(samples, 500'000'000).translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(BodyPoseAt(samples, 1'500'000'000).translation().x(), 5.0, 1e-12);
  EXPECT_NEAR(BodyPoseAt(samples, -500'000'000).translation().x(), -0.5, 1e-12);  // extrapolated back
}

}  // namespace
}  // namespace forestinv::odometry
