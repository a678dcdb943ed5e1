#pragma once
// The error-state Kalman filter's state and its IMU propagation (Solà,
// "Quaternion kinematics for the error-state Kalman filter", 2017, §5; the
// same model as FAST-LIO2 without the extrinsic and gravity states: gravity is
// fixed along world −z by the initialisation, the extrinsic comes from input).
//
// Nominal state: world_from_body rotation R, position p, velocity v, gyro bias
// b_g, accelerometer bias b_a. Error state (15): δp, δv, δθ, δb_g, δb_a, with the
// rotation error on the right: R_true = R · Exp(δθ).
//   ṗ = v,  v̇ = R (a_m − b_a) + g,  Ṙ = R [ω_m − b_g]×,  ḃ = white noise.
#include <Eigen/Core>
#include <cstdint>

#include "forestinv/config/odometry_options.hpp"

namespace forestinv::odometry {

// Indices of the error-state blocks.
enum ErrorBlock : int { kPos = 0, kVel = 3, kRot = 6, kGyroBias = 9, kAccelBias = 12, kErrorDim = 15 };

using Covariance15 = Eigen::Matrix<double, kErrorDim, kErrorDim>;
using ErrorVector15 = Eigen::Matrix<double, kErrorDim, 1>;

struct NavState {
  int64_t stamp_ns = 0;
  Eigen::Matrix3d world_from_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

// x ⊞ δ: applies an error-state vector to the nominal state.
NavState BoxPlus(const NavState& x, const ErrorVector15& delta);
// x ⊟ y: the error-state vector δ with y ⊞ δ = x (to first order in the rotation).
ErrorVector15 BoxMinus(const NavState& x, const NavState& y);

// Continuous-time noise densities (squared per step: σ²·dt).
struct ImuNoise {
  double gyro = 0, accel = 0, gyro_walk = 0, accel_walk = 0;
  static ImuNoise FromOptions(const config::OdometryOptions& options);
};

// The rates used over one propagation step, kept for deskewing.
struct ImuRates {
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();  // bias-corrected
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();  // kinematic (gravity removed)
};

// Advances x and P from x->stamp_ns to to_stamp_ns with the gyro and
// accelerometer readings held constant over the step (the caller passes the
// mean of the step's two samples). Returns the rates used.
ImuRates Propagate(const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, int64_t to_stamp_ns,
                   const Eigen::Vector3d& gravity_world_m_s2, const ImuNoise& noise, NavState* x,
                   Covariance15* covariance);

}  // namespace forestinv::odometry
