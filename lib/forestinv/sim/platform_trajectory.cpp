#include "forestinv/sim/platform_trajectory.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr double kPi = 3.141592653589793;
constexpr double kDegToRad = kPi / 180.0;

// Ramps: at least 3 s, and long enough that the peak acceleration of the
// cycloidal ramp, 2·speed/ramp, stays below 0.3 m/s².
constexpr double kMinRampS = 3.0;
constexpr double kMaxRampAccelM_S2 = 0.3;

constexpr double kBumpMinHz = 1.0, kBumpMaxHz = 3.0;
constexpr int kBumpComponents = 3;

constexpr double kBackpackMinHeightM = 1.0, kBackpackDefaultHeightM = 1.7;
constexpr double kSwayYawDeg = 2.0, kSwayRollDeg = 1.5, kSwayPitchDeg = 1.0;

// Uniform in [0, 1) from the top 53 bits: the same on every standard library,
// unlike std::uniform_real_distribution.
double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

void CheckOptions(const config::PlatformOptions& platform) {
  std::string why;
  if (!platform.Check(&why)) throw Error("platform." + why);
}

}  // namespace

PlatformTrajectory::PlatformTrajectory(const config::PlatformOptions& platform,
                                       double plot_size_x_m, double plot_size_y_m,
                                       const std::function<double(double, double)>& ground_height_m,
                                       uint64_t seed) {
  CheckOptions(platform);
  path_ = PlanPath(platform.path, plot_size_x_m, plot_size_y_m, platform.path_inset_m);
  ground_ = GroundProfile(path_, ground_height_m, GroundFootprint{});
  vehicle_ = platform.kind == "vehicle";
  sensor_height_m_ = vehicle_ || platform.sensor_height_m > kBackpackMinHeightM
                         ? platform.sensor_height_m
                         : kBackpackDefaultHeightM;

  const double speed = platform.speed_m_s;
  const double travel_s = platform.duration_s - platform.still_start_s;
  const double ramp_s =
      std::min(std::max(kMinRampS, 2 * speed / kMaxRampAccelM_S2), 0.5 * travel_s);
  double distance_m = speed * (travel_s - ramp_s);
  if (!path_.closed) distance_m = std::min(distance_m, path_.LengthM());
  motion_ = SpeedProfile(platform.still_start_s, distance_m, speed, ramp_s);
  duration_s_ = path_.closed ? platform.duration_s : std::min(platform.duration_s, motion_.StopS());

  // Oscillations are sinusoids in distance whose frequency at cruise speed is
  // f, i.e. wavenumber 2π f / speed; their phases (and bump frequencies) are
  // seeded. The xor tag keeps this stream apart from other users of `seed`.
  std::mt19937_64 rng(seed ^ 0x706c6174666f726dULL);
  auto wavenumber = [&](double hz) { return 2 * kPi * hz / speed; };
  auto phase = [&]() { return 2 * kPi * Uniform(rng); };
  if (vehicle_) {
    const double bump_rad = platform.bump_amplitude_deg * kDegToRad;
    for (std::vector<Wave>* waves : {&pitch_waves_, &roll_waves_}) {
      double weight_sum = 0;
      for (int k = 0; k < kBumpComponents; ++k) {
        Wave w;
        w.amplitude = 0.5 + 0.5 * Uniform(rng);
        w.wavenumber_rad_m = wavenumber(kBumpMinHz + (kBumpMaxHz - kBumpMinHz) * Uniform(rng));
        w.phase_rad = phase();
        weight_sum += w.amplitude;
        waves->push_back(w);
      }
      // The weights sum to one, so |bump| ≤ bump_amplitude_deg.
      for (Wave& w : *waves) w.amplitude *= bump_rad / weight_sum;
    }
  } else {
    // A step is one bob; a stride (two steps) one sway left and right.
    const double step_hz = platform.step_frequency_hz;
    bob_waves_ = {{platform.bob_amplitude_m, wavenumber(step_hz), phase()}};
    pitch_waves_ = {{kSwayPitchDeg * kDegToRad, wavenumber(step_hz), phase()}};
    roll_waves_ = {{kSwayRollDeg * kDegToRad, wavenumber(0.5 * step_hz), phase()}};
    yaw_waves_ = {{kSwayYawDeg * kDegToRad, wavenumber(0.5 * step_hz), phase()}};
  }
}

PlatformTrajectory::WaveSum PlatformTrajectory::Sum(const std::vector<Wave>& waves, double s_m) {
  WaveSum sum;
  for (const Wave& w : waves) {
    const double angle = w.wavenumber_rad_m * s_m + w.phase_rad;
    const double sin_a = std::sin(angle), cos_a = std::cos(angle);
    sum.value += w.amplitude * sin_a;
    sum.d1 += w.amplitude * w.wavenumber_rad_m * cos_a;
    sum.d2 -= w.amplitude * w.wavenumber_rad_m * w.wavenumber_rad_m * sin_a;
  }
  return sum;
}

BodyState PlatformTrajectory::StateAt(double t_s) const {
  // Chain rule throughout: for any f(s), df/dt = f'·ṡ and d²f/dt² = f''·ṡ² + f'·s̈.
  const PathMotion m = motion_.At(t_s);
  const double s = m.s_m, s_dot = m.speed_m_s, s_ddot = m.accel_m_s2;
  const UniformCubicSpline<2>::Sample xy = path_.xy_of_s.Evaluate(s);
  const GroundProfile::Sample ground = ground_.At(s);
  const WaveSum bob = Sum(bob_waves_, s);

  BodyState state;
  const Eigen::Vector3d p(xy.value.x(), xy.value.y(),
                          ground.value(0) + sensor_height_m_ + bob.value);
  const Eigen::Vector3d dp_ds(xy.d1.x(), xy.d1.y(), ground.d1(0) + bob.d1);
  const Eigen::Vector3d d2p_ds2(xy.d2.x(), xy.d2.y(), ground.d2(0) + bob.d2);
  state.velocity_world_m_s = dp_ds * s_dot;
  state.accel_world_m_s2 = d2p_ds2 * (s_dot * s_dot) + dp_ds * s_ddot;

  // Attitude R = Rz(ψ)·Ry(β)·Rx(φ): heading ψ from the path tangent, β = −pitch
  // (a positive rotation about body y puts the nose down), roll φ.
  const WaveSum yaw_sway = Sum(yaw_waves_, s);
  const WaveSum pitch_extra = Sum(pitch_waves_, s);
  const WaveSum roll_extra = Sum(roll_waves_, s);
  const double tangent_sq = xy.d1.squaredNorm();
  const double psi = std::atan2(xy.d1.y(), xy.d1.x()) + yaw_sway.value;
  // dψ/ds of the tangent angle is the signed curvature (x'y'' − y'x'')/|p'|².
  const double dpsi_ds = (xy.d1.x() * xy.d2.y() - xy.d1.y() * xy.d2.x()) / tangent_sq + yaw_sway.d1;
  const double terrain_pitch = vehicle_ ? ground.value(1) : 0.0;
  const double terrain_pitch_ds = vehicle_ ? ground.d1(1) : 0.0;
  const double terrain_roll = vehicle_ ? ground.value(2) : 0.0;
  const double terrain_roll_ds = vehicle_ ? ground.d1(2) : 0.0;
  const double beta = -(terrain_pitch + pitch_extra.value);
  const double dbeta_ds = -(terrain_pitch_ds + pitch_extra.d1);
  const double phi = terrain_roll + roll_extra.value;
  const double dphi_ds = terrain_roll_ds + roll_extra.d1;

  const Eigen::Matrix3d rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  state.world_from_body.linear() = rz * ry * rx;
  state.world_from_body.translation() = p;
  // Body rate of a z-y-x Euler sequence: each angle rate about its own axis,
  // expressed in the body frame by the rotations that follow it.
  state.angular_velocity_body_rad_s =
      rx.transpose() * (ry.transpose() * Eigen::Vector3d::UnitZ() * (dpsi_ds * s_dot) +
                        Eigen::Vector3d::UnitY() * (dbeta_ds * s_dot)) +
      Eigen::Vector3d::UnitX() * (dphi_ds * s_dot);
  return state;
}

std::unique_ptr<Trajectory> MakePlatformTrajectory(
    const config::PlatformOptions& platform, double plot_size_x_m, double plot_size_y_m,
    const std::function<double(double, double)>& ground_height_m, uint64_t seed) {
  return std::make_unique<PlatformTrajectory>(platform, plot_size_x_m, plot_size_y_m,
                                              ground_height_m, seed);
}

std::vector<Eigen::Vector2d> PlatformPathXY(const config::PlatformOptions& platform,
                                            double plot_size_x_m, double plot_size_y_m,
                                            double spacing_m) {
  CheckOptions(platform);
  return PathPolyline(PlanPath(platform.path, plot_size_x_m, plot_size_y_m, platform.path_inset_m),
                      spacing_m);
}

}  // namespace forestinv::sim
