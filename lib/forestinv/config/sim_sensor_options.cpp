#include "forestinv/config/sim_sensor_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// Rings per model: a positive points_per_second must give at least one point
// per ring per frame, or the model would produce empty frames.
int RingsOf(const std::string& model) {
  if (model == "mid360") return 4;
  if (model == "vlp16") return 16;
  if (model == "os1-64") return 64;
  return 0;
}

bool Fail(std::string* why, const std::string& message) {
  *why = message;
  return false;
}

}  // namespace

bool SensorOptions::Check(std::string* why) const {
  const int rings = RingsOf(model);
  if (rings == 0) {
    return Fail(why, "model: must be one of mid360, vlp16, os1-64 (got \"" + model + "\")");
  }
  // Written as !(x in range) so NaN fails too.
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 100)) {
    return Fail(why, "frame_rate_hz: must be in (0, 100]");
  }
  if (!(points_per_second >= 0 && points_per_second <= 1e7)) {
    return Fail(why, "points_per_second: must be 0 (datasheet) or in (0, 1e7]");
  }
  if (points_per_second > 0 && points_per_second < rings * frame_rate_hz) {
    return Fail(why, "points_per_second: must be at least one point per ring per frame (" +
                         std::to_string(rings * frame_rate_hz) + " for " + model + ")");
  }
  if (!(min_range_m >= 0)) return Fail(why, "min_range_m: must be >= 0");
  if (!(max_range_m > min_range_m && max_range_m <= 1000)) {
    return Fail(why, "max_range_m: must be > min_range_m and <= 1000");
  }
  if (!(range_noise_m >= 0 && range_noise_m <= 1)) {
    return Fail(why, "range_noise_m: must be in [0, 1]");
  }
  if (!(dropout_probability >= 0 && dropout_probability < 1)) {
    return Fail(why, "dropout_probability: must be in [0, 1)");
  }
  if (!(beam_divergence_mrad >= 0 && beam_divergence_mrad <= 100)) {
    return Fail(why, "beam_divergence_mrad: must be in [0, 100]");
  }
  const auto& e = imu_from_lidar_xyz_qxyzw;
  for (double value : e) {
    if (!std::isfinite(value)) return Fail(why, "imu_from_lidar_xyz_qxyzw: must be finite");
  }
  const double norm = std::sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5] + e[6] * e[6]);
  if (std::abs(norm - 1.0) > 1e-3) {
    return Fail(why, "imu_from_lidar_xyz_qxyzw: quaternion must have unit norm (norm " +
                         std::to_string(norm) + ")");
  }
  if (!(std::abs(lidar_time_offset_s) <= 1)) {
    return Fail(why, "lidar_time_offset_s: must be in [-1, 1]");
  }
  return true;
}

}  // namespace forestinv::config
