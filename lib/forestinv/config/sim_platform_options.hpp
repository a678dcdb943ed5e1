#pragma once
// The simulated platform, its path and its IMU (simulate config sections
// "platform" and "imu").
#include <array>
#include <string>

namespace forestinv::config {

struct PlatformOptions {
  std::string kind = "vehicle";  // vehicle (terrain-following, bumps) | backpack (walking bob)
  std::string path = "loop";     // loop (closed, around/through the plot) | lawnmower | transect (open)
  double speed_m_s = 0.5;
  double duration_s = 180.0;      // survey length, including the still start
  double still_start_s = 2.0;     // stationary interval at the start (IMU initialisation)
  double sensor_height_m = 0.8;   // IMU height above the ground
  double bump_amplitude_deg = 2.0;  // vehicle pitch/roll from terrain bumps (deg)
  double bob_amplitude_m = 0.03;    // backpack vertical bob (m) at the step frequency
  double step_frequency_hz = 1.8;   // walking cadence (backpack)
  double path_inset_m = 2.0;        // loop/lawnmower distance inside the plot edge (m)

  template <class V>
  void Visit(V& v) {
    v("kind", kind, "platform: vehicle | backpack");
    v("path", path, "path: loop | lawnmower | transect");
    v("speed_m_s", speed_m_s, "platform speed (m/s)");
    v("duration_s", duration_s, "survey duration including the still start (s)");
    v("still_start_s", still_start_s, "stationary interval at the start (s)");
    v("sensor_height_m", sensor_height_m, "IMU height above ground (m)");
    v("bump_amplitude_deg", bump_amplitude_deg, "vehicle pitch/roll from bumps (deg)");
    v("bob_amplitude_m", bob_amplitude_m, "backpack vertical bob (m)");
    v("step_frequency_hz", step_frequency_hz, "walking cadence (Hz)");
    v("path_inset_m", path_inset_m, "path distance inside the plot edge (m)");
  }
  bool Check(std::string* why) const;
};

struct ImuSimOptions {
  double rate_hz = 200.0;
  std::string accel_unit = "m/s2";       // m/s2 | g (Livox MID360 reports g)
  double gyro_noise_rad_s_sqrt_hz = 1.7e-4;   // white noise density
  double accel_noise_m_s2_sqrt_hz = 2.0e-3;
  double gyro_bias_walk_rad_s2_sqrt_hz = 2.0e-5;  // bias random walk
  double accel_bias_walk_m_s3_sqrt_hz = 3.0e-4;
  double gyro_bias_initial_rad_s = 0.002;     // 1-sigma of the initial bias
  double accel_bias_initial_m_s2 = 0.02;

  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "IMU sample rate (Hz)");
    v("accel_unit", accel_unit, "accelerometer unit written: m/s2 | g");
    v("gyro_noise_rad_s_sqrt_hz", gyro_noise_rad_s_sqrt_hz, "gyro white noise density");
    v("accel_noise_m_s2_sqrt_hz", accel_noise_m_s2_sqrt_hz, "accelerometer white noise density");
    v("gyro_bias_walk_rad_s2_sqrt_hz", gyro_bias_walk_rad_s2_sqrt_hz, "gyro bias random walk");
    v("accel_bias_walk_m_s3_sqrt_hz", accel_bias_walk_m_s3_sqrt_hz, "accelerometer bias random walk");
    v("gyro_bias_initial_rad_s", gyro_bias_initial_rad_s, "1-sigma initial gyro bias");
    v("accel_bias_initial_m_s2", accel_bias_initial_m_s2, "1-sigma initial accelerometer bias");
  }
  bool Check(std::string* why) const;
};

// A GNSS receiver on the platform, written as sensor_msgs/NavSatFix. The
// simulator's world frame is the east-north-up tangent frame at origin_*.
// Error model: white noise plus a first-order Gauss–Markov bias per axis
// (σ bias_sigma, correlation time bias_time_constant_s), the slowly wandering
// multipath error of a receiver under a canopy; the covariance written is the
// total error's (noise² + bias²), as a receiver would report it.
struct GnssSimOptions {
  bool enabled = false;
  double rate_hz = 5.0;
  double origin_latitude_deg = 61.8483;  // a boreal plot (Hyytiälä, Finland)
  double origin_longitude_deg = 24.2950;
  double origin_altitude_m = 180.0;  // above the WGS84 ellipsoid
  double horizontal_noise_m = 0.5;   // 1-sigma white noise
  double vertical_noise_m = 1.0;
  double horizontal_bias_m = 1.0;  // 1-sigma of the Gauss-Markov bias
  double vertical_bias_m = 2.0;
  double bias_time_constant_s = 60.0;
  // The antenna in the body (IMU) frame (m).
  std::array<double, 3> antenna_in_body_m{0, 0, 0.3};

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "write a GNSS NavSatFix topic");
    v("rate_hz", rate_hz, "fixes per second");
    v("origin_latitude_deg", origin_latitude_deg, "latitude of the world frame's origin (deg, WGS84)");
    v("origin_longitude_deg", origin_longitude_deg, "longitude of the world frame's origin (deg, WGS84)");
    v("origin_altitude_m", origin_altitude_m, "ellipsoidal height of the world frame's origin (m)");
    v("horizontal_noise_m", horizontal_noise_m, "1-sigma white noise, east and north (m)");
    v("vertical_noise_m", vertical_noise_m, "1-sigma white noise, up (m)");
    v("horizontal_bias_m", horizontal_bias_m, "1-sigma of the wandering (Gauss-Markov) bias, east and north (m)");
    v("vertical_bias_m", vertical_bias_m, "1-sigma of the wandering bias, up (m)");
    v("bias_time_constant_s", bias_time_constant_s, "correlation time of the bias (s)");
    v("antenna_in_body_m", antenna_in_body_m, "antenna position in the body (IMU) frame: x y z (m)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
