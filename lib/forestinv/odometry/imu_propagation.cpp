#include "forestinv/odometry/imu_propagation.hpp"

#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {

NavState BoxPlus(const NavState& x, const ErrorVector15& delta) {
  NavState out = x;
  out.position_m += delta.segment<3>(kPos);
  out.velocity_m_s += delta.segment<3>(kVel);
  out.world_from_body = x.world_from_body * ExpSO3(delta.segment<3>(kRot));
  out.gyro_bias_rad_s += delta.segment<3>(kGyroBias);
  out.accel_bias_m_s2 += delta.segment<3>(kAccelBias);
  return out;
}

ErrorVector15 BoxMinus(const NavState& x, const NavState& y) {
  ErrorVector15 d;
  d.segment<3>(kPos) = x.position_m - y.position_m;
  d.segment<3>(kVel) = x.velocity_m_s - y.velocity_m_s;
  d.segment<3>(kRot) = LogSO3(y.world_from_body.transpose() * x.world_from_body);
  d.segment<3>(kGyroBias) = x.gyro_bias_rad_s - y.gyro_bias_rad_s;
  d.segment<3>(kAccelBias) = x.accel_bias_m_s2 - y.accel_bias_m_s2;
  return d;
}

ImuNoise ImuNoise::FromOptions(const config::OdometryOptions& o) {
  ImuNoise n;
  n.gyro = o.gyro_noise_rad_s_sqrt_hz * o.gyro_noise_rad_s_sqrt_hz;
  n.accel = o.accel_noise_m_s2_sqrt_hz * o.accel_noise_m_s2_sqrt_hz;
  n.gyro_walk = o.gyro_bias_walk_rad_s2_sqrt_hz * o.gyro_bias_walk_rad_s2_sqrt_hz;
  n.accel_walk = o.accel_bias_walk_m_s3_sqrt_hz * o.accel_bias_walk_m_s3_sqrt_hz;
  return n;
}

ImuRates Propagate(const Eigen::Vector3d& gyro_rad_s, const Eigen::Vector3d& accel_m_s2, int64_t to_stamp_ns,
                   const Eigen::Vector3d& gravity_world_m_s2, const ImuNoise& noise, NavState* x,
                   Covariance15* covariance) {
  const double dt_s = (to_stamp_ns - x->stamp_ns) * 1e-9;
  const Eigen::Vector3d omega = gyro_rad_s - x->gyro_bias_rad_s;
  const Eigen::Vector3d f_body = accel_m_s2 - x->accel_bias_m_s2;
  const Eigen::Matrix3d& r = x->world_from_body;
  ImuRates rates;
  rates.omega_body_rad_s = omega;
  rates.accel_world_m_s2 = r * f_body + gravity_world_m_s2;

  // Error-state transition (Solà 2017, eq. 270 with the right rotation error):
  //   δp' = δp + δv dt
  //   δv' = δv − R [f]× δθ dt − R δb_a dt
  //   δθ' = Exp(−ω dt) δθ − δb_g dt
  Covariance15 f = Covariance15::Identity();
  f.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt_s;
  f.block<3, 3>(kVel, kRot) = -r * Skew(f_body) * dt_s;
  f.block<3, 3>(kVel, kAccelBias) = -r * dt_s;
  f.block<3, 3>(kRot, kRot) = ExpSO3(-omega * dt_s);
  f.block<3, 3>(kRot, kGyroBias) = -Eigen::Matrix3d::Identity() * dt_s;
  Covariance15& p = *covariance;
  p = f * p * f.transpose();
  // Noise enters δv through R (isotropic, so R drops out), δθ directly.
  p.block<3, 3>(kVel, kVel).diagonal().array() += noise.accel * dt_s;
  p.block<3, 3>(kRot, kRot).diagonal().array() += noise.gyro * dt_s;
  p.block<3, 3>(kGyroBias, kGyroBias).diagonal().array() += noise.gyro_walk * dt_s;
  p.block<3, 3>(kAccelBias, kAccelBias).diagonal().array() += noise.accel_walk * dt_s;

  x->position_m += x->velocity_m_s * dt_s + 0.5 * rates.accel_world_m_s2 * dt_s * dt_s;
  x->velocity_m_s += rates.accel_world_m_s2 * dt_s;
  x->world_from_body = r * ExpSO3(omega * dt_s);
  x->stamp_ns = to_stamp_ns;
  return rates;
}

}  // namespace forestinv::odometry
