#pragma once
// The unit of IMU acceleration. sensor_msgs/Imu specifies m/s², but several
// drivers (Livox's built-in IMU among them) publish g. At rest the specific
// force is gravity, so its magnitude tells the unit: ≈ 1 → g, ≈ 9.8 → m/s².
#include <Eigen/Core>
#include <string>
#include <vector>

namespace forestinv::io {

inline constexpr double kStandardGravityMs2 = 9.80665;

enum class AccelUnit { kMetersPerSecond2, kG };

// "m/s2" or "g" (the spelling of input.imu_accel_unit).
const char* AccelUnitName(AccelUnit unit);
// Factor that converts a value in `unit` to m/s².
double AccelUnitToMs2(AccelUnit unit);

struct AccelUnitResult {
  AccelUnit unit = AccelUnit::kMetersPerSecond2;
  // Mean |accel| over the still samples, in the data's own unit (1.0 for g).
  double gravity_norm = 0;
  size_t samples_used = 0;
  bool forced = false;  // taken from the option, not detected
};

// Detects the unit from the first samples of a log (raw accelerations and
// gyro rates, same length), or honours `forced` ("g" or "m/s2"; "auto"
// detects). Throws Error naming `where` and input.imu_accel_unit when the
// gravity magnitude fits neither unit or there are no samples to judge by.
AccelUnitResult DetectAccelUnit(const std::vector<Eigen::Vector3d>& accel_raw,
                                const std::vector<Eigen::Vector3d>& gyro_rad_s, const std::string& forced,
                                const std::string& where);

}  // namespace forestinv::io
