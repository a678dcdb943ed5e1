#include "forestinv/sim/imu_synth.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/normal_source.hpp"

namespace forestinv::sim {

std::vector<ImuSample> SynthesizeImu(const Trajectory& trajectory,
                                     const config::ImuSimOptions& options, double gravity_m_s2,
                                     uint64_t seed, int64_t start_stamp_ns,
                                     std::vector<ImuBiasSample>* true_biases) {
  std::string why;
  if (!options.Check(&why)) throw Error("imu." + why);
  const double rate = options.rate_hz;
  const double dt = 1.0 / rate;
  const double sqrt_rate = std::sqrt(rate), sqrt_dt = std::sqrt(dt);
  const Eigen::Vector3d gravity_world(0, 0, -gravity_m_s2);
  // The xor tag keeps this stream apart from other users of `seed`.
  NormalSource normal(seed ^ 0x696d7573796e7468ULL);

  // Fixed draw order (initial biases, then per sample: gyro noise, accel
  // noise, gyro walk, accel walk), whatever is zero, so one option does not
  // reshuffle the others' randomness.
  Eigen::Vector3d gyro_bias = normal.Next3(options.gyro_bias_initial_rad_s);
  Eigen::Vector3d accel_bias = normal.Next3(options.accel_bias_initial_m_s2);
  const double gyro_noise = options.gyro_noise_rad_s_sqrt_hz * sqrt_rate;
  const double accel_noise = options.accel_noise_m_s2_sqrt_hz * sqrt_rate;
  const double gyro_walk = options.gyro_bias_walk_rad_s2_sqrt_hz * sqrt_dt;
  const double accel_walk = options.accel_bias_walk_m_s3_sqrt_hz * sqrt_dt;

  // 1e-9 s of slack so a duration that is a whole number of periods keeps its
  // last sample despite rounding in duration·rate.
  const int64_t count = static_cast<int64_t>(std::floor(trajectory.DurationS() * rate + 1e-9)) + 1;
  std::vector<ImuSample> samples(static_cast<size_t>(count));
  if (true_biases != nullptr) true_biases->assign(static_cast<size_t>(count), ImuBiasSample{});
  for (int64_t k = 0; k < count; ++k) {
    const int64_t offset_ns = std::llround(static_cast<double>(k) * 1e9 / rate);
    const BodyState state = trajectory.StateAt(static_cast<double>(offset_ns) * 1e-9);
    const Eigen::Matrix3d world_from_body = state.world_from_body.linear();
    ImuSample& sample = samples[static_cast<size_t>(k)];
    sample.stamp_ns = start_stamp_ns + offset_ns;
    sample.gyro_rad_s = state.angular_velocity_body_rad_s + gyro_bias + normal.Next3(gyro_noise);
    // Specific force: what the proof mass feels, acceleration minus gravity.
    sample.accel_m_s2 = world_from_body.transpose() * (state.accel_world_m_s2 - gravity_world) +
                        accel_bias + normal.Next3(accel_noise);
    if (true_biases != nullptr) {
      ImuBiasSample& truth = (*true_biases)[static_cast<size_t>(k)];
      truth.stamp_ns = sample.stamp_ns;
      truth.gyro_bias_rad_s = gyro_bias;
      truth.accel_bias_m_s2 = accel_bias;
    }
    gyro_bias += normal.Next3(gyro_walk);
    accel_bias += normal.Next3(accel_walk);
  }
  return samples;
}

double AccelUnitScale(const std::string& accel_unit) {
  if (accel_unit == "m/s2") return 1.0;
  if (accel_unit == "g") return 1.0 / kStandardGravityMs2;
  throw Error("imu.accel_unit: must be m/s2 or g (got \"" + accel_unit + "\")");
}

}  // namespace forestinv::sim
