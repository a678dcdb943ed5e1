#include "forestinv/config/input_options.hpp"

#include <cmath>

namespace forestinv::config {

bool InputOptions::Check(std::string* why) const {
  static const char* kTimes[] = {"auto", "none", "velodyne", "ouster", "livox", "hesai"};
  bool known_time = false;
  for (const char* t : kTimes) known_time = known_time || point_time == t;
  if (!known_time) {
    *why = "point_time: must be one of auto, none, velodyne, ouster, livox, hesai (got \"" +
           point_time + "\")";
    return false;
  }
  if (imu_accel_unit != "auto" && imu_accel_unit != "g" && imu_accel_unit != "m/s2") {
    *why = "imu_accel_unit: must be auto, g or m/s2 (got \"" + imu_accel_unit + "\")";
    return false;
  }
  const auto& e = imu_from_lidar_xyz_qxyzw;
  const double qn = std::sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5] + e[6] * e[6]);
  if (std::abs(qn - 1.0) > 1e-3) {
    *why = "imu_from_lidar_xyz_qxyzw: quaternion must have unit norm (norm " + std::to_string(qn) + ")";
    return false;
  }
  if (!(max_imu_gap_s > 0)) {
    *why = "max_imu_gap_s: must be > 0";
    return false;
  }
  if (!(min_range_m >= 0)) {
    *why = "min_range_m: must be >= 0";
    return false;
  }
  if (max_points_per_scan < 1) {
    *why = "max_points_per_scan: must be >= 1";
    return false;
  }
  if (!(min_imu_rate_hz >= 0)) {
    *why = "min_imu_rate_hz: must be >= 0";
    return false;
  }
  return true;
}

}  // namespace forestinv::config
