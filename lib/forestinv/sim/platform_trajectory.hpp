#pragma once
// A ground platform — a small vehicle or a walker with a backpack scanner —
// travelling a planned path (path_planner.hpp) over the terrain, as a
// Trajectory of its IMU ("body": x forward, y left, z up; world z up).
//
// Timeline: at rest for still_start_s (exactly zero velocity and rotation
// rate, so an IMU sees only gravity, bias and noise), a smooth ramp up to
// speed_m_s (speed_profile.hpp; ≥ 3 s, peak acceleration ≤ 0.3 m/s²), cruise,
// and a mirrored smooth stop. speed_m_s is the horizontal speed along the
// path (on a slope the 3-D speed is larger by 1/cos(slope)).
//   - loop: keeps going round for the whole duration_s (laps repeat) and
//     stops exactly at duration_s, wherever that is on the loop. It ends at
//     its start when duration_s = still_start_s + RampS() + n·length/speed.
//   - lawnmower, transect: stop at the end of the path; when that comes
//     before duration_s, the trajectory ends there (DurationS() is shorter,
//     nothing is spent standing still). A path longer than the time allows
//     ends wherever the platform is at duration_s.
//
// Vehicle: the IMU rides sensor_height_m vertically above the ground point
// under it; pitch and roll follow the ground under a 1.0 × 0.8 m wheel
// footprint (body z = terrain normal on a plane), plus seeded bumps: pitch
// and roll oscillations, three sinusoids each at 1–3 Hz (at cruise speed),
// together bounded by bump_amplitude_deg. Bumps are a function of distance
// (they come from the ground), so they stop when the vehicle does.
// Backpack: heading along the path with ±2° yaw sway and ±1.5° roll sway at
// the stride frequency (half the step frequency), ±1° pitch sway and a
// vertical bob of bob_amplitude_m at step_frequency_hz; upright (no terrain
// pitch). Carried at sensor_height_m above the ground when that is above
// 1 m, else at 1.7 m (the vehicle default 0.8 m is no backpack height).
//
// Everything is an analytic function of the distance s(t): position, its
// first and second time derivatives and the body rate are exact derivatives
// of one another (v = dp/dt, a = dv/dt, [ω]× = Rᵀ dR/dt) to rounding.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "forestinv/config/sim_platform_options.hpp"
#include "forestinv/sim/ground_profile.hpp"
#include "forestinv/sim/path_planner.hpp"
#include "forestinv/sim/speed_profile.hpp"
#include "forestinv/sim/trajectory.hpp"

namespace forestinv::sim {

class PlatformTrajectory final : public Trajectory {
 public:
  // ground_height_m(x, y): ground height (m) at world x, y (e.g. a lambda over
  // Terrain::HeightAt); sampled along the path here, not kept. Throws Error
  // naming platform.<key> for bad options, or when the path does not fit.
  PlatformTrajectory(const config::PlatformOptions& platform, double plot_size_x_m,
                     double plot_size_y_m,
                     const std::function<double(double, double)>& ground_height_m, uint64_t seed);

  double DurationS() const override { return duration_s_; }
  // Pure function of t (no caches), so safe to call from several threads.
  BodyState StateAt(double t_s) const override;

  const PlannedPath& Path() const { return path_; }
  // The nominal path, points every ~spacing_m (closed: last = first).
  std::vector<Eigen::Vector2d> PathPolylineXY(double spacing_m = 0.5) const {
    return PathPolyline(path_, spacing_m);
  }
  const SpeedProfile& Motion() const { return motion_; }
  double SensorHeightM() const { return sensor_height_m_; }

 private:
  // A sinusoid in distance along the path: amplitude · sin(wavenumber·s + phase).
  struct Wave {
    double amplitude = 0, wavenumber_rad_m = 0, phase_rad = 0;
  };
  struct WaveSum {
    double value = 0, d1 = 0, d2 = 0;  // and its d/ds, d²/ds²
  };
  static WaveSum Sum(const std::vector<Wave>& waves, double s_m);

  PlannedPath path_;
  GroundProfile ground_;
  SpeedProfile motion_;
  bool vehicle_ = true;
  double sensor_height_m_ = 0.8;
  double duration_s_ = 0;
  // Vehicle bumps or backpack sway (rad), and the backpack bob (m).
  std::vector<Wave> pitch_waves_, roll_waves_, yaw_waves_, bob_waves_;
};

// The trajectory behind the Trajectory interface (see PlatformTrajectory).
std::unique_ptr<Trajectory> MakePlatformTrajectory(
    const config::PlatformOptions& platform, double plot_size_x_m, double plot_size_y_m,
    const std::function<double(double, double)>& ground_height_m, uint64_t seed);

// The nominal path only (no terrain needed), e.g. for the scene generator to
// keep trees out of a corridor around it; points every ~spacing_m, the same
// path MakePlatformTrajectory follows. Throws Error like PlanPath.
std::vector<Eigen::Vector2d> PlatformPathXY(const config::PlatformOptions& platform,
                                            double plot_size_x_m, double plot_size_y_m,
                                            double spacing_m = 0.5);

}  // namespace forestinv::sim
