#pragma once
// Synthetic GNSS fixes along a true trajectory (error model in
// config::GnssSimOptions): the antenna's true position in the world frame —
// the east-north-up frame at the options' origin — plus white noise and a
// Gauss–Markov bias per axis,
//   b_{k+1} = φ b_k + √(1 − φ²) σ_b n_k,  φ = exp(−Δt / τ),  b_0 ~ N(0, σ_b²),
// converted to WGS84 latitude, longitude and ellipsoidal height.
#include <cstdint>
#include <vector>

#include "forestinv/config/sim_platform_options.hpp"
#include "forestinv/core/log_messages.hpp"
#include "forestinv/sim/trajectory.hpp"

namespace forestinv::sim {

// Fixes at t = k / rate_hz for every such t in [0, trajectory.DurationS()],
// stamped start_stamp_ns + round(t·1e9), status 0 (fix), with the error's
// variance per axis. Deterministic for a seed. Throws Error naming
// gnss.<key> for bad options.
std::vector<GnssFix> SynthesizeGnss(const Trajectory& trajectory, const config::GnssSimOptions& options,
                                    uint64_t seed, int64_t start_stamp_ns);

}  // namespace forestinv::sim
