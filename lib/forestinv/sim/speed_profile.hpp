#pragma once
// Distance travelled along a path against time: at rest until StartS(), a
// smooth ramp up to the cruise speed, cruise, and a mirrored ramp down that
// ends at StopS() after exactly DistanceM(). Speed and acceleration are
// continuous (and so is jerk), so the body's acceleration never steps.
namespace forestinv::sim {

struct PathMotion {
  double s_m = 0;         // distance along the path
  double speed_m_s = 0;   // ds/dt
  double accel_m_s2 = 0;  // d²s/dt²
};

class SpeedProfile {
 public:
  SpeedProfile() = default;
  // Starts moving at start_s; ramp_s > 0 is the length of each ramp. A
  // distance shorter than cruise_speed·ramp_s overlaps the two ramps and the
  // cruise speed is never reached (the peak is lower; the distance is kept).
  SpeedProfile(double start_s, double distance_m, double cruise_speed_m_s, double ramp_s);

  // Defined for every t (at rest before StartS() and after StopS()).
  PathMotion At(double t_s) const;

  double StartS() const { return start_s_; }
  double StopS() const { return start_s_ + distance_m_ / speed_m_s_ + ramp_s_; }
  double DistanceM() const { return distance_m_; }
  double RampS() const { return ramp_s_; }

 private:
  double start_s_ = 0, distance_m_ = 0, speed_m_s_ = 1, ramp_s_ = 1;
};

}  // namespace forestinv::sim
