#pragma once
// Initialisation from the still interval at the start of a log: while the
// platform stands still the accelerometer reads only gravity (plus bias and
// noise) and the gyro only its bias, so the mean accelerometer direction gives
// the initial roll and pitch (yaw is free: the map frame starts with the
// body's heading), its magnitude the local gravity, and the mean gyro rate the
// gyro bias. The accelerometer bias cannot be told apart from a tilt here; the
// filter estimates it later.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/core/log_messages.hpp"

namespace forestinv::odometry {

struct ImuInit {
  int64_t stamp_ns = 0;  // of the last sample averaged: the filter starts here
  Eigen::Matrix3d world_from_body = Eigen::Matrix3d::Identity();  // gravity along world −z
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  double gravity_m_s2 = 0;  // |mean accelerometer|
  size_t num_samples = 0;
  double gyro_rms_rad_s = 0, accel_rms_m_s2 = 0;  // scatter around the means
};

// Collects samples until they span options.init_still_s.
class ImuInitializer {
 public:
  explicit ImuInitializer(const config::OdometryOptions& options) : options_(options) {}
  // Adds a sample; true once the still interval is complete, and then Result()
  // is ready. Throws Error when the interval is not still ("the log starts
  // moving"), naming the option that judged it.
  bool Add(const ImuSample& sample);
  const ImuInit& Result() const { return result_; }
  // Stamp of the first sample (0 before any).
  int64_t FirstStamp() const { return first_stamp_ns_; }

 private:
  void Finish();
  config::OdometryOptions options_;
  std::vector<ImuSample> samples_;
  ImuInit result_;
  bool done_ = false;
  int64_t first_stamp_ns_ = 0;
};

}  // namespace forestinv::odometry
