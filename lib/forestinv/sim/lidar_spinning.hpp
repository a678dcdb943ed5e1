#pragma once
// Spinning multi-beam LiDARs: Velodyne VLP-16 and Ouster OS1-64. Both spin
// clockwise seen from above (azimuth decreasing with time, as the real heads
// turn) at one revolution per frame, starting frame k at azimuth 0.
#include "forestinv/sim/lidar_model.hpp"

namespace forestinv::sim {

// VLP-16: 16 lasers at −15°…+15° every 2°. Timing per the VLP-16 user
// manual (ch. 9, "Firing timing"): the lasers fire one after another every
// 2.304 µs, then recharge for 18.432 µs, a 55.296 µs cycle (≈ 289 k points/s,
// 0.2° azimuth steps at 10 Hz). Laser IDs interleave low and high beams
// (ID 0 = −15°, 1 = +1°, 2 = −13°, …); ring is the driver's ring number,
// 0 = lowest beam. A points_per_second other than the datasheet rate
// stretches the whole cycle in proportion.
class Vlp16Model : public LidarModel {
 public:
  Vlp16Model(double frame_rate_hz, double points_per_second);

  std::vector<Beam> FrameBeams(int64_t frame_index) const override;
  int NumRings() const override { return 16; }
  std::string Name() const override { return "vlp16"; }
  double FrameRateHz() const override { return frame_rate_hz_; }
  double PointsPerSecond() const override { return 16.0 / cycle_s_; }

  // Elevation (rad) of a ring (0 = lowest).
  static double RingElevationRad(int ring);

 private:
  double frame_rate_hz_;
  double cycle_s_;   // one firing of all 16 lasers plus recharge
  double firing_s_;  // time between two lasers in a cycle
};

// OS1-64: 64 beams spread uniformly over ±16.6° (ring 0 = top beam, as the
// Ouster driver numbers channels), all fired at once per column; 1024
// columns per revolution by default. Column c of a frame fires at
// c / (columns · frame_rate_hz). A points_per_second sets the column count to
// round(points_per_second / (64 · frame_rate_hz)). The real sensor's per-beam
// azimuth offsets (staggered detectors) are not modelled.
class Os1Model : public LidarModel {
 public:
  Os1Model(double frame_rate_hz, double points_per_second);

  std::vector<Beam> FrameBeams(int64_t frame_index) const override;
  int NumRings() const override { return 64; }
  std::string Name() const override { return "os1-64"; }
  double FrameRateHz() const override { return frame_rate_hz_; }
  double PointsPerSecond() const override { return 64.0 * columns_ * frame_rate_hz_; }

  int Columns() const { return columns_; }
  static double RingElevationRad(int ring);  // ring 0 = +16.6°, ring 63 = −16.6°

 private:
  double frame_rate_hz_;
  int columns_;
};

}  // namespace forestinv::sim
