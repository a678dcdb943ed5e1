#include "forestinv/config/sim_platform_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// "key: must be ..." with the offending value, the form every Check() uses;
// the config loader adds the section prefix.
bool Fail(std::string* why, const std::string& key, const std::string& rule, double value) {
  *why = key + ": must be " + rule + " (got " + std::to_string(value) + ")";
  return false;
}

bool FailText(std::string* why, const std::string& key, const std::string& rule,
              const std::string& value) {
  *why = key + ": must be " + rule + " (got \"" + value + "\")";
  return false;
}

// NaN compares false with everything, so every rule is written as "holds"
// rather than "is violated": a NaN then fails it too.
bool Positive(double x) { return std::isfinite(x) && x > 0; }
bool NonNegative(double x) { return std::isfinite(x) && x >= 0; }

}  // namespace

bool PlatformOptions::Check(std::string* why) const {
  if (kind != "vehicle" && kind != "backpack") {
    return FailText(why, "kind", "vehicle or backpack", kind);
  }
  if (path != "loop" && path != "lawnmower" && path != "transect") {
    return FailText(why, "path", "loop, lawnmower or transect", path);
  }
  // An upper bound keeps the path splines' sampling (a few cm per IMU sample)
  // and the ramp lengths meaningful; no ground platform in a forest is faster.
  if (!Positive(speed_m_s) || speed_m_s > 20.0) {
    return Fail(why, "speed_m_s", "> 0 and <= 20", speed_m_s);
  }
  if (!NonNegative(still_start_s)) return Fail(why, "still_start_s", ">= 0", still_start_s);
  if (!Positive(duration_s) || !(duration_s > still_start_s)) {
    return Fail(why, "duration_s",
                "> 0 and longer than still_start_s (" + std::to_string(still_start_s) + " s)",
                duration_s);
  }
  if (!Positive(sensor_height_m)) return Fail(why, "sensor_height_m", "> 0", sensor_height_m);
  if (!NonNegative(bump_amplitude_deg) || bump_amplitude_deg > 30.0) {
    return Fail(why, "bump_amplitude_deg", "in [0, 30]", bump_amplitude_deg);
  }
  if (!NonNegative(bob_amplitude_m) || bob_amplitude_m > 0.5) {
    return Fail(why, "bob_amplitude_m", "in [0, 0.5]", bob_amplitude_m);
  }
  if (!Positive(step_frequency_hz) || step_frequency_hz > 5.0) {
    return Fail(why, "step_frequency_hz", "> 0 and <= 5", step_frequency_hz);
  }
  // Whether the inset leaves room for a path depends on the plot size, which
  // lives in another section: MakePlatformTrajectory checks that.
  if (!NonNegative(path_inset_m)) return Fail(why, "path_inset_m", ">= 0", path_inset_m);
  return true;
}

bool ImuSimOptions::Check(std::string* why) const {
  if (!Positive(rate_hz) || rate_hz > 10000.0) {
    return Fail(why, "rate_hz", "> 0 and <= 10000", rate_hz);
  }
  if (accel_unit != "m/s2" && accel_unit != "g") {
    return FailText(why, "accel_unit", "m/s2 or g", accel_unit);
  }
  const std::pair<const char*, double> non_negative[] = {
      {"gyro_noise_rad_s_sqrt_hz", gyro_noise_rad_s_sqrt_hz},
      {"accel_noise_m_s2_sqrt_hz", accel_noise_m_s2_sqrt_hz},
      {"gyro_bias_walk_rad_s2_sqrt_hz", gyro_bias_walk_rad_s2_sqrt_hz},
      {"accel_bias_walk_m_s3_sqrt_hz", accel_bias_walk_m_s3_sqrt_hz},
      {"gyro_bias_initial_rad_s", gyro_bias_initial_rad_s},
      {"accel_bias_initial_m_s2", accel_bias_initial_m_s2},
  };
  for (const auto& [key, value] : non_negative) {
    if (!NonNegative(value)) return Fail(why, key, ">= 0", value);
  }
  return true;
}

bool GnssSimOptions::Check(std::string* why) const {
  if (!Positive(rate_hz) || rate_hz > 100.0) return Fail(why, "rate_hz", "> 0 and <= 100", rate_hz);
  if (!std::isfinite(origin_latitude_deg) || std::abs(origin_latitude_deg) > 89.0) {
    return Fail(why, "origin_latitude_deg", "within [-89, 89]", origin_latitude_deg);
  }
  if (!std::isfinite(origin_longitude_deg) || std::abs(origin_longitude_deg) > 180.0) {
    return Fail(why, "origin_longitude_deg", "within [-180, 180]", origin_longitude_deg);
  }
  if (!std::isfinite(origin_altitude_m) || std::abs(origin_altitude_m) > 10000.0) {
    return Fail(why, "origin_altitude_m", "within [-10000, 10000]", origin_altitude_m);
  }
  const std::pair<const char*, double> non_negative[] = {
      {"horizontal_noise_m", horizontal_noise_m}, {"vertical_noise_m", vertical_noise_m},
      {"horizontal_bias_m", horizontal_bias_m},   {"vertical_bias_m", vertical_bias_m},
  };
  for (const auto& [key, value] : non_negative) {
    if (!NonNegative(value)) return Fail(why, key, ">= 0", value);
  }
  if (!Positive(bias_time_constant_s)) return Fail(why, "bias_time_constant_s", "> 0", bias_time_constant_s);
  for (const double x : antenna_in_body_m) {
    if (!std::isfinite(x) || std::abs(x) > 10.0) return Fail(why, "antenna_in_body_m", "within 10 m of the body", x);
  }
  return true;
}

}  // namespace forestinv::config
