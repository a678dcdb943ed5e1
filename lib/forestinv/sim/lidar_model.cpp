#include "forestinv/sim/lidar_model.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/lidar_mid360.hpp"
#include "forestinv/sim/lidar_spinning.hpp"

namespace forestinv::sim {

namespace {

// Smallest j with j · event_period_s >= t_s, found with the same product the
// callers use for event times, so membership tests agree with it exactly.
int64_t FirstEventAtOrAfter(double t_s, double event_period_s) {
  auto j = static_cast<int64_t>(std::ceil(t_s / event_period_s));
  while (j > 0 && static_cast<double>(j - 1) * event_period_s >= t_s) --j;
  while (static_cast<double>(j) * event_period_s < t_s) ++j;
  return j;
}

}  // namespace

EventRange FrameEventRange(int64_t frame_index, double frame_period_s, double event_period_s) {
  const double start_s = static_cast<double>(frame_index) * frame_period_s;
  const double end_s = static_cast<double>(frame_index + 1) * frame_period_s;
  return {FirstEventAtOrAfter(start_s, event_period_s), FirstEventAtOrAfter(end_s, event_period_s)};
}

double FrameTimeOffset(double event_time_s, int64_t frame_index, double frame_period_s) {
  const double offset = event_time_s - static_cast<double>(frame_index) * frame_period_s;
  if (offset < 0) return 0;
  const double last = std::nextafter(frame_period_s, 0.0);
  return offset > last ? last : offset;
}

std::unique_ptr<LidarModel> MakeLidarModel(const config::SensorOptions& sensor) {
  std::string why;
  if (!sensor.Check(&why)) throw Error("sensor." + why);
  if (sensor.model == "mid360") {
    return std::make_unique<Mid360Model>(sensor.frame_rate_hz, sensor.points_per_second);
  }
  if (sensor.model == "vlp16") {
    return std::make_unique<Vlp16Model>(sensor.frame_rate_hz, sensor.points_per_second);
  }
  if (sensor.model == "os1-64") {
    return std::make_unique<Os1Model>(sensor.frame_rate_hz, sensor.points_per_second);
  }
  // Check() already rejects other names; kept so a model added to Check but
  // not here fails loudly.
  throw Error("sensor.model: no scan pattern for \"" + sensor.model + "\"");
}

}  // namespace forestinv::sim
