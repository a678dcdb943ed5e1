#pragma once
// Simulated LiDAR scan patterns: which directions a sensor fires in during
// one frame, and when. The survey simulation (survey_sim.hpp) turns the beams
// into points by casting them from the sensor pose at each beam's own time.
//
// Conventions for every model: the LiDAR frame is x forward, y left, z up;
// azimuth is measured about +z from +x (counter-clockwise seen from above),
// elevation above the xy plane. Frame k spans [k, k + 1) / frame_rate_hz on
// the sensor's continuous firing clock, so consecutive frames tile time with
// no gap and no overlap, and a frame's beams are listed in firing order.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/config/sim_sensor_options.hpp"

namespace forestinv::sim {

struct Beam {
  float azimuth_rad;
  float elevation_rad;
  double time_offset_s;  // from the frame start, in [0, 1 / frame_rate_hz)
  uint16_t ring;         // laser / line index as the driver reports it (per model)
};

// Unit direction of a beam in the LiDAR frame.
inline Eigen::Vector3f BeamDirection(const Beam& beam) {
  const float c = std::cos(beam.elevation_rad);
  return {c * std::cos(beam.azimuth_rad), c * std::sin(beam.azimuth_rad),
          std::sin(beam.elevation_rad)};
}

class LidarModel {
 public:
  virtual ~LidarModel() = default;
  // The beams fired during frame `frame_index` (>= 0), in firing order.
  virtual std::vector<Beam> FrameBeams(int64_t frame_index) const = 0;
  virtual int NumRings() const = 0;
  virtual std::string Name() const = 0;  // the sensor.model value
  virtual double FrameRateHz() const = 0;
  virtual double PointsPerSecond() const = 0;  // beams fired per second (the effective rate)
};

// The model named by sensor.model, at sensor.frame_rate_hz and
// sensor.points_per_second (0 = the datasheet rate). Throws Error naming
// sensor.model for an unknown model and sensor.* for values it cannot use.
std::unique_ptr<LidarModel> MakeLidarModel(const config::SensorOptions& sensor);

// For models that fire on a fixed clock: the event indices j whose times
// j · event_period_s fall in frame `frame_index` of length frame_period_s,
// [begin, end). Adjacent frames share their boundary, so every event belongs
// to exactly one frame whatever the rounding.
struct EventRange {
  int64_t begin = 0;
  int64_t end = 0;
};
EventRange FrameEventRange(int64_t frame_index, double frame_period_s, double event_period_s);

// Offset of an event at absolute time event_time_s from the start of frame
// `frame_index`, clamped into [0, frame_period_s) against rounding.
double FrameTimeOffset(double event_time_s, int64_t frame_index, double frame_period_s);

}  // namespace forestinv::sim
