#include "forestinv/sim/imu_synth.hpp"

#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

// Standard normal draws by the Box–Muller transform on mt19937_64 bits: the
// sequence is the same on every standard library (std::normal_distribution's
// algorithm is implementation-defined).
class NormalSource {
 public:
  explicit NormalSource(uint64_t seed) : rng_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1] so the log is finite; u2 in [0, 1).
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 6.283185307179586 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }
  Eigen::Vector3d Next3(double sigma) {
    const double x = Next(), y = Next(), z = Next();
    return sigma * Eigen::Vector3d(x, y, z);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace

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
