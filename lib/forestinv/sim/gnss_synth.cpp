#include "forestinv/sim/gnss_synth.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/sim/normal_source.hpp"

namespace forestinv::sim {

std::vector<GnssFix> SynthesizeGnss(const Trajectory& trajectory, const config::GnssSimOptions& o, uint64_t seed,
                                    int64_t start_stamp_ns) {
  std::string why;
  if (!o.Check(&why)) throw Error("gnss." + why);
  const LocalTangentFrame frame({o.origin_latitude_deg, o.origin_longitude_deg, o.origin_altitude_m});
  const Eigen::Vector3d antenna(o.antenna_in_body_m[0], o.antenna_in_body_m[1], o.antenna_in_body_m[2]);
  const Eigen::Vector3d noise_sigma(o.horizontal_noise_m, o.horizontal_noise_m, o.vertical_noise_m);
  const Eigen::Vector3d bias_sigma(o.horizontal_bias_m, o.horizontal_bias_m, o.vertical_bias_m);
  const double dt = 1.0 / o.rate_hz;
  const double phi = std::exp(-dt / o.bias_time_constant_s);
  const double drive = std::sqrt(1.0 - phi * phi);
  NormalSource normal(seed ^ 0x676e737373796e74ULL);  // xor tag: a stream of its own
  // Fixed draw order (initial bias, then per fix: noise, bias step).
  Eigen::Vector3d bias = bias_sigma.cwiseProduct(normal.Next3(1.0));
  std::vector<GnssFix> fixes;
  const double duration = trajectory.DurationS();
  for (int64_t k = 0;; ++k) {
    const int64_t offset_ns = std::llround(static_cast<double>(k) * dt * 1e9);
    const double t = static_cast<double>(offset_ns) * 1e-9;
    if (t > duration) break;
    const Eigen::Vector3d truth = trajectory.StateAt(t).world_from_body * antenna;
    const Eigen::Vector3d noise = noise_sigma.cwiseProduct(normal.Next3(1.0));
    const Geodetic g = frame.GeodeticFromEnu(truth + bias + noise);
    GnssFix fix;
    fix.stamp_ns = start_stamp_ns + offset_ns;
    fix.latitude_deg = g.latitude_deg;
    fix.longitude_deg = g.longitude_deg;
    fix.altitude_m = g.altitude_m;
    fix.status = 0;
    fix.position_variance_m2 = noise_sigma.cwiseAbs2() + bias_sigma.cwiseAbs2();
    fixes.push_back(fix);
    bias = phi * bias + drive * bias_sigma.cwiseProduct(normal.Next3(1.0));
  }
  return fixes;
}

}  // namespace forestinv::sim
