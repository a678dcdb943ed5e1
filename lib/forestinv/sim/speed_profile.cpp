#include "forestinv/sim/speed_profile.hpp"

#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586;

// The unit ramp of the cycloidal motion law (the classic cam profile):
// speed rises 0 → 1 over [0, T] as r'(τ) = τ/T − sin(2πτ/T)/2π, with
// acceleration r''(τ) = (1 − cos(2πτ/T))/T, which is zero at both ends, so
// it joins rest and cruise without a step. r(τ) is its integral from 0.
struct Ramp {
  double r, r_dot, r_ddot;
};

Ramp UnitRamp(double tau, double period) {
  if (tau <= 0) return {0, 0, 0};
  if (tau >= period) return {tau - 0.5 * period, 1, 0};
  const double x = kTwoPi * tau / period;
  const double half_sin = std::sin(0.5 * x);
  // cos x − 1 written as −2 sin²(x/2), which keeps precision near τ = 0.
  return {tau * tau / (2 * period) - period * 2 * half_sin * half_sin / (kTwoPi * kTwoPi),
          tau / period - std::sin(x) / kTwoPi, 2 * half_sin * half_sin / period};
}

}  // namespace

SpeedProfile::SpeedProfile(double start_s, double distance_m, double cruise_speed_m_s,
                           double ramp_s)
    : start_s_(start_s), distance_m_(distance_m), speed_m_s_(cruise_speed_m_s), ramp_s_(ramp_s) {
  if (!(cruise_speed_m_s > 0) || !(ramp_s > 0) || !(distance_m >= 0)) {
    throw Error("SpeedProfile: needs speed > 0, ramp > 0, distance >= 0 (got " +
                std::to_string(cruise_speed_m_s) + ", " + std::to_string(ramp_s) + ", " +
                std::to_string(distance_m) + ")");
  }
}

// s(t) = V·[r(t − t0) − r(t − t1)] with t1 = t0 + distance/V: the ramp down is
// the ramp up shifted by t1 − t0 and subtracted, so s(∞) = V·(t1 − t0).
PathMotion SpeedProfile::At(double t_s) const {
  PathMotion m;
  // Exactly at rest after the stop (the difference below would carry rounding).
  if (t_s >= StopS()) {
    m.s_m = distance_m_;
    return m;
  }
  const double t1 = start_s_ + distance_m_ / speed_m_s_;
  const Ramp up = UnitRamp(t_s - start_s_, ramp_s_);
  const Ramp down = UnitRamp(t_s - t1, ramp_s_);
  m.s_m = speed_m_s_ * (up.r - down.r);
  m.speed_m_s = speed_m_s_ * (up.r_dot - down.r_dot);
  m.accel_m_s2 = speed_m_s_ * (up.r_ddot - down.r_ddot);
  return m;
}

}  // namespace forestinv::sim
