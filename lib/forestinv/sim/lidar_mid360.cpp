#include "forestinv/sim/lidar_mid360.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr double kDegToRad = kPi / 180;
constexpr double kDatasheetPointsPerSecond = 200000;
constexpr int kNumLines = 4;
constexpr double kMinElevationRad = -7 * kDegToRad;
constexpr double kMaxElevationRad = 52 * kDegToRad;

// Scan rates, chosen mutually irrational (golden ratio, π, √3) so no
// combination of them repeats: the traces of frame k never coincide with
// those of an earlier frame. The fast elevation rate sets how many vertical
// passes a frame holds: 4 lines × 2 passes per cycle × 251 Hz × 0.1 s ≈ 200
// passes round the horizon, ~1.8° apart, and each frame shifts them.
constexpr double kGoldenRatio = 1.6180339887498949;
constexpr double kAzimuthRevPerS = 10.0 / kGoldenRatio;  // ≈ 6.18 rev/s
const double kFastElevationHz = 80 * kPi;                // ≈ 251.3 Hz
const double kSlowWobbleHz = 23 * std::sqrt(3.0);        // ≈ 39.8 Hz
// The slow term wobbles the fast oscillation's phase (rad), so successive
// passes are unevenly spaced, like the beat of two rotating prisms.
constexpr double kWobbleRad = 1.3;
// Elevation swing shape: asin(k·sin φ) / asin(k) is a triangle wave with
// rounded turns. Near k = 1 it dwells evenly over the whole field of view
// (a plain sinusoid would pile points up at −7° and +52°), while k < 1 keeps
// the mirror motion smooth.
constexpr double kTurnSharpness = 0.97;

// Fractional part, so phases stay accurate after hours of firing time.
double Frac(double x) { return x - std::floor(x); }

}  // namespace

Mid360Model::Mid360Model(double frame_rate_hz, double points_per_second)
    : frame_rate_hz_(frame_rate_hz),
      points_per_second_(points_per_second > 0 ? points_per_second : kDatasheetPointsPerSecond) {
  if (!(frame_rate_hz_ > 0)) throw Error("sensor.frame_rate_hz: must be > 0");
}

Beam Mid360Model::BeamAt(int64_t point_index) const {
  const double t = static_cast<double>(point_index) * (1.0 / points_per_second_);
  const int line = static_cast<int>(point_index % kNumLines);
  // Lines are a quarter turn apart in azimuth and start their elevation
  // oscillations at unrelated phases.
  const double azimuth_turns = Frac(kAzimuthRevPerS * t + 0.25 * line);
  const double wobble = kWobbleRad * std::sin(kTwoPi * Frac(kSlowWobbleHz * t + 0.414214 * line));
  const double fast_phase = kTwoPi * Frac(kFastElevationHz * t + 0.381966 * line) + wobble;
  const double swing = std::asin(kTurnSharpness * std::sin(fast_phase)) / std::asin(kTurnSharpness);
  const double mid = 0.5 * (kMaxElevationRad + kMinElevationRad);
  const double half = 0.5 * (kMaxElevationRad - kMinElevationRad);
  Beam beam;
  // Wrapped to [-π, π) like every model's azimuth.
  beam.azimuth_rad =
      static_cast<float>(kTwoPi * azimuth_turns - (azimuth_turns >= 0.5 ? kTwoPi : 0));
  beam.elevation_rad = static_cast<float>(mid + half * swing);
  beam.time_offset_s = 0;
  beam.ring = static_cast<uint16_t>(line);
  return beam;
}

std::vector<Beam> Mid360Model::FrameBeams(int64_t frame_index) const {
  if (frame_index < 0) throw Error("Mid360Model: frame index must be >= 0");
  const double frame_period_s = 1.0 / frame_rate_hz_;
  const double point_period_s = 1.0 / points_per_second_;
  const EventRange range = FrameEventRange(frame_index, frame_period_s, point_period_s);
  std::vector<Beam> beams;
  beams.reserve(static_cast<size_t>(range.end - range.begin));
  for (int64_t j = range.begin; j < range.end; ++j) {
    Beam beam = BeamAt(j);
    beam.time_offset_s =
        FrameTimeOffset(static_cast<double>(j) * point_period_s, frame_index, frame_period_s);
    beams.push_back(beam);
  }
  return beams;
}

}  // namespace forestinv::sim
