#pragma once
// Livox MID360: 360° × (−7°…+52°), four laser lines, non-repetitive scanning.
//
// The real sensor steers its lines with rotating optics whose rates are not
// in a rational ratio, so the pattern never closes: one frame samples a
// sparse set of wavy traces and successive frames fill the gaps. This model
// reproduces that behaviour, not Livox's exact trace: each line sweeps in
// azimuth at a steady rate and swings in elevation as a rounded triangle
// wave (even dwell over the whole FoV) whose phase a slower term wobbles
// (the beat of two rotating prisms, cf. Risley prism scanners),
// with all rates mutually irrational. The pattern is a function of absolute
// firing time, so frame k continues exactly where frame k − 1 stopped.
#include "forestinv/sim/lidar_model.hpp"

namespace forestinv::sim {

class Mid360Model : public LidarModel {
 public:
  // points_per_second 0 takes the datasheet 200 000.
  Mid360Model(double frame_rate_hz, double points_per_second);

  std::vector<Beam> FrameBeams(int64_t frame_index) const override;
  int NumRings() const override { return 4; }
  std::string Name() const override { return "mid360"; }
  double FrameRateHz() const override { return frame_rate_hz_; }
  double PointsPerSecond() const override { return points_per_second_; }

  // The beam fired as point `point_index` of the continuous stream (time
  // point_index / PointsPerSecond()), with time_offset_s left at 0.
  Beam BeamAt(int64_t point_index) const;

 private:
  double frame_rate_hz_;
  double points_per_second_;
};

}  // namespace forestinv::sim
