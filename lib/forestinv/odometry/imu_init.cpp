#include "forestinv/odometry/imu_init.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

namespace {

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

bool ImuInitializer::Add(const ImuSample& sample) {
  if (done_) return true;
  if (!sample.gyro_rad_s.allFinite() || !sample.accel_m_s2.allFinite()) {
    throw Error("odometry: IMU sample at " + std::to_string(sample.stamp_ns) + " ns is not finite");
  }
  if (samples_.empty()) first_stamp_ns_ = sample.stamp_ns;
  samples_.push_back(sample);
  const double span_s = (samples_.back().stamp_ns - samples_.front().stamp_ns) * 1e-9;
  if (span_s + 1e-9 < options_.init_still_s) return false;
  Finish();
  done_ = true;
  return true;
}

void ImuInitializer::Finish() {
  const double n = static_cast<double>(samples_.size());
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero(), accel_mean = Eigen::Vector3d::Zero();
  for (const auto& s : samples_) {
    gyro_mean += s.gyro_rad_s / n;
    accel_mean += s.accel_m_s2 / n;
  }
  double gyro_ss = 0, accel_ss = 0;
  for (const auto& s : samples_) {
    gyro_ss += (s.gyro_rad_s - gyro_mean).squaredNorm();
    accel_ss += (s.accel_m_s2 - accel_mean).squaredNorm();
  }
  result_.gyro_rms_rad_s = std::sqrt(gyro_ss / n);
  result_.accel_rms_m_s2 = std::sqrt(accel_ss / n);
  const std::string over = " over the first " + Fixed(options_.init_still_s, 2) +
                           " s of IMU: the log starts moving, and an initial attitude needs the "
                           "platform to stand still at the start (";
  if (gyro_mean.norm() > options_.init_max_gyro_rad_s) {
    throw Error("odometry: mean gyro rate " + Fixed(gyro_mean.norm(), 4) + " rad/s" + over +
                "limit odometry.init_max_gyro_rad_s = " + Fixed(options_.init_max_gyro_rad_s, 4) + ")");
  }
  if (result_.gyro_rms_rad_s > options_.init_max_gyro_rms_rad_s) {
    throw Error("odometry: gyro scatter " + Fixed(result_.gyro_rms_rad_s, 4) + " rad/s RMS" + over +
                "limit odometry.init_max_gyro_rms_rad_s = " + Fixed(options_.init_max_gyro_rms_rad_s, 4) + ")");
  }
  if (result_.accel_rms_m_s2 > options_.init_max_accel_rms_m_s2) {
    throw Error("odometry: accelerometer scatter " + Fixed(result_.accel_rms_m_s2, 4) + " m/s2 RMS" + over +
                "limit odometry.init_max_accel_rms_m_s2 = " + Fixed(options_.init_max_accel_rms_m_s2, 4) + ")");
  }
  if (!(accel_mean.norm() > 1.0)) {
    throw Error("odometry: mean accelerometer " + Fixed(accel_mean.norm(), 3) +
                " m/s2 at rest: no gravity to align with (check input.imu_accel_unit)");
  }
  result_.stamp_ns = samples_.back().stamp_ns;
  result_.num_samples = samples_.size();
  result_.gyro_bias_rad_s = gyro_mean;
  result_.gravity_m_s2 = accel_mean.norm();
  // At rest the specific force is −g: it points up, so the rotation taking the
  // body's measured "up" to world +z levels the body.
  result_.world_from_body =
      Eigen::Quaterniond::FromTwoVectors(accel_mean, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace forestinv::odometry
