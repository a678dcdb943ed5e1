// IMU initialisation: the attitude levels the measured gravity, the gyro bias
// is the mean rate, and a log that starts moving is refused with a message
// naming the option that judged it.
#include "forestinv/odometry/imu_init.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {
namespace {

// 200 Hz samples of a body at rest, tilted by `world_from_body`, with a gyro
// bias and white noise; `turn_rad_s` adds a rotation rate about body z.
std::vector<ImuSample> StillSamples(const Eigen::Matrix3d& world_from_body, const Eigen::Vector3d& gyro_bias,
                                    double seconds, double turn_rad_s = 0) {
  std::mt19937 rng(7);
  std::normal_distribution<double> gyro_noise(0, 2.4e-3), accel_noise(0, 0.03);
  std::vector<ImuSample> out;
  for (int k = 0; k <= static_cast<int>(seconds * 200); ++k) {
    ImuSample s;
    s.stamp_ns = 1'000'000'000 + int64_t{k} * 5'000'000;
    s.gyro_rad_s = gyro_bias + Eigen::Vector3d(0, 0, turn_rad_s) +
                   Eigen::Vector3d(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
    s.accel_m_s2 = world_from_body.transpose() * Eigen::Vector3d(0, 0, 9.81) +
                   Eigen::Vector3d(accel_noise(rng), accel_noise(rng), accel_noise(rng));
    out.push_back(s);
  }
  return out;
}

TEST(ImuInit, LevelsGravityAndMeasuresTheGyroBias) {
  const Eigen::Matrix3d tilt =
      (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Vector3d bias(0.002, -0.001, 0.003);
  config::OdometryOptions options;
  ImuInitializer init(options);
  size_t used = 0;
  for (const auto& s : StillSamples(tilt, bias, 2.0)) {
    ++used;
    if (init.Add(s)) break;
  }
  EXPECT_EQ(used, 201u);  // 1 s at 200 Hz, both ends included
  const ImuInit& r = init.Result();
  EXPECT_EQ(r.stamp_ns, 2'000'000'000);
  EXPECT_EQ(init.FirstStamp(), 1'000'000'000);
  EXPECT_NEAR(r.gravity_m_s2, 9.81, 0.01);
  EXPECT_LT((r.gyro_bias_rad_s - bias).norm(), 5e-4);
  // Gravity seen in the body, rotated into the world, points up.
  const Eigen::Vector3d up = r.world_from_body * (tilt.transpose() * Eigen::Vector3d::UnitZ());
  EXPECT_LT((up - Eigen::Vector3d::UnitZ()).norm(), 5e-3);
  // Roll and pitch are the truth's (yaw is free): compare tilts of the body z axis.
  const Eigen::Vector3d body_z = r.world_from_body.col(2), true_z = tilt.col(2);
  EXPECT_NEAR(body_z.z(), true_z.z(), 1e-4);
}

TEST(ImuInit, RefusesALogThatStartsTurning) {
  ImuInitializer init{config::OdometryOptions()};
  try {
    for (const auto& s : StillSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 2.0, 0.2)) {
      if (init.Add(s)) break;
    }
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("starts moving"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("odometry.init_max_gyro_rad_s"), std::string::npos) << e.what();
  }
}

TEST(ImuInit, RefusesALogThatStartsShaking) {
  auto samples = StillSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 2.0);
  for (size_t k = 0; k < samples.size(); ++k) samples[k].accel_m_s2.x() += 0.5 * std::sin(0.2 * double(k));
  ImuInitializer init{config::OdometryOptions()};
  try {
    for (const auto& s : samples) {
      if (init.Add(s)) break;
    }
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("odometry.init_max_accel_rms_m_s2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::odometry
