// IMU propagation against the simulator: noise-free synthetic IMU readings
// along a real platform trajectory integrate back to its poses; the error
// state's ⊞/⊟ are inverses; the covariance grows as the noise model says.
#include "forestinv/odometry/imu_propagation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "forestinv/sim/imu_synth.hpp"
#include "forestinv/sim/platform_trajectory.hpp"

namespace forestinv::odometry {
namespace {

TEST(ImuPropagation, IntegratesNoiseFreeImuBackToTheTrajectory) {
  config::PlatformOptions platform;
  platform.duration_s = 12;
  platform.still_start_s = 1;
  const auto trajectory = sim::MakePlatformTrajectory(
      platform, 25, 25, [](double x, double y) { return 0.05 * x + 0.02 * y; }, 3);
  config::ImuSimOptions imu_options;
  imu_options.gyro_noise_rad_s_sqrt_hz = imu_options.accel_noise_m_s2_sqrt_hz = 0;
  imu_options.gyro_bias_walk_rad_s2_sqrt_hz = imu_options.accel_bias_walk_m_s3_sqrt_hz = 0;
  imu_options.gyro_bias_initial_rad_s = imu_options.accel_bias_initial_m_s2 = 0;
  const double g = sim::kStandardGravityMs2;
  const auto imu = sim::SynthesizeImu(*trajectory, imu_options, g, 1, 0);

  NavState x;
  const sim::BodyState s0 = trajectory->StateAt(0);
  x.world_from_body = s0.world_from_body.linear();
  x.position_m = s0.world_from_body.translation();
  Covariance15 p = Covariance15::Zero();
  const ImuNoise noise = ImuNoise::FromOptions(config::OdometryOptions());
  for (size_t k = 1; k < imu.size(); ++k) {
    Propagate(0.5 * (imu[k - 1].gyro_rad_s + imu[k].gyro_rad_s), 0.5 * (imu[k - 1].accel_m_s2 + imu[k].accel_m_s2),
              imu[k].stamp_ns, Eigen::Vector3d(0, 0, -g), noise, &x, &p);
  }
  const sim::BodyState end = trajectory->StateAt(imu.back().stamp_ns * 1e-9);
  const double position_error = (x.position_m - end.world_from_body.translation()).norm();
  const double rotation_error_deg =
      Eigen::AngleAxisd(end.world_from_body.linear().transpose() * x.world_from_body).angle() * 180 / M_PI;
  // 12 s of dead reckoning at 200 Hz with second-order steps: millimetres, not metres.
  EXPECT_LT(position_error, 0.02) << position_error;
  EXPECT_LT(rotation_error_deg, 0.02) << rotation_error_deg;
  EXPECT_LT((x.velocity_m_s - end.velocity_world_m_s).norm(), 0.005);
  // The covariance grew, stayed symmetric and positive definite.
  EXPECT_GT(p(kPos, kPos), 0);
  EXPECT_LT((p - p.transpose()).norm(), 1e-12);
  EXPECT_EQ(Eigen::LLT<Covariance15>(p + 1e-15 * Covariance15::Identity()).info(), Eigen::Success);
}

TEST(ImuPropagation, BoxPlusAndBoxMinusAreInverses) {
  NavState x;
  x.world_from_body = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  x.position_m = Eigen::Vector3d(1, -2, 3);
  ErrorVector15 d;
  for (int i = 0; i < kErrorDim; ++i) d(i) = 0.01 * (i + 1) * (i % 2 ? -1 : 1);
  const ErrorVector15 back = BoxMinus(BoxPlus(x, d), x);
  EXPECT_LT((back - d).norm(), 1e-12);
}

// A body at rest with no initial uncertainty: the yaw variance grows as
// σ_g²·t from the gyro noise plus σ_bw²·t³/3 from the bias random walk
// integrated into the angle (a sum over 200 steps, so to ~1 %).
TEST(ImuPropagation, CovarianceFollowsTheNoiseModel) {
  config::OdometryOptions options;
  const ImuNoise noise = ImuNoise::FromOptions(options);
  NavState x;
  Covariance15 p = Covariance15::Zero();
  const Eigen::Vector3d g(0, 0, -9.81);
  for (int k = 1; k <= 200; ++k) {
    Propagate(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), int64_t{k} * 5'000'000, g, noise, &x, &p);
  }
  EXPECT_NEAR(p(kRot + 2, kRot + 2), noise.gyro * 1.0 + noise.gyro_walk / 3.0, 0.01 * noise.gyro_walk);
  EXPECT_GT(p(kVel, kVel), noise.accel * 1.0);  // plus tilt errors leaking into velocity
  EXPECT_LT(x.position_m.norm(), 1e-12);        // gravity cancelled exactly
}

}  // namespace
}  // namespace forestinv::odometry
