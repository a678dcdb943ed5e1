#pragma once
// Synthetic IMU readings along a true trajectory: the exact body rate and
// specific force, plus the usual error model (e.g. Kalibr's IMU noise model,
// github.com/ethz-asl/kalibr/wiki/IMU-Noise-Model):
//   gyro  = ω_body + b_g + n_g
//   accel = R_world_from_bodyᵀ (a_world − g_world) + b_a + n_a,  g_world = (0, 0, −g)
// so a level IMU at rest reads +g along body z. n is white with discrete
// σ = density·√rate; b starts at N(0, σ_initial²) and random-walks with
// σ_step = walk·√dt.
//
// Units: samples are SI (ImuSample::accel_m_s2 is m/s²) whatever
// ImuSimOptions::accel_unit says; whoever writes a log multiplies the
// accelerometer by AccelUnitScale(accel_unit) to store it in g when asked.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/sim_platform_options.hpp"
#include "forestinv/core/log_messages.hpp"
#include "forestinv/sim/trajectory.hpp"

namespace forestinv::sim {

inline constexpr double kStandardGravityMs2 = 9.80665;  // m/s², as io::kStandardGravityMs2

// The true biases in effect for one sample (same index as the samples).
struct ImuBiasSample {
  int64_t stamp_ns = 0;
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d::Zero();
};

// Samples at t = k / rate_hz for every such t in [0, trajectory.DurationS()],
// stamped start_stamp_ns + round(t·1e9) (and evaluated at exactly that
// rounded time). Deterministic for a seed. When true_biases is given it
// receives the biases of every sample. Throws Error naming imu.<key> for bad
// options.
std::vector<ImuSample> SynthesizeImu(const Trajectory& trajectory,
                                     const config::ImuSimOptions& options, double gravity_m_s2,
                                     uint64_t seed, int64_t start_stamp_ns,
                                     std::vector<ImuBiasSample>* true_biases = nullptr);

// Factor from m/s² to the unit written for the accelerometer: 1 for "m/s2",
// 1/9.80665 for "g" (a g-unit IMU reports in standard gravities). Throws
// Error naming imu.accel_unit for anything else.
double AccelUnitScale(const std::string& accel_unit);

}  // namespace forestinv::sim
