#include "forestinv/sim/lidar_spinning.hpp"

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr double kDegToRad = kPi / 180;

constexpr double kVlp16CycleS = 55.296e-6;
constexpr double kVlp16FiringS = 2.304e-6;
constexpr int kVlp16Lasers = 16;
// Elevation (deg) by laser ID, the order in which a cycle fires them.
constexpr double kVlp16LaserElevationDeg[kVlp16Lasers] = {-15, 1, -13, 3,  -11, 5,  -9, 7,
                                                          -7,  9, -5,  11, -3,  13, -1, 15};

constexpr int kOs1Beams = 64;
constexpr double kOs1HalfFovDeg = 16.6;
constexpr int kOs1DatasheetColumns = 1024;

// Clockwise spin, one revolution per frame: azimuth at absolute firing time
// t, wrapped to [-π, π).
float SpinAzimuth(double t_s, double frame_rate_hz) {
  const double turns = t_s * frame_rate_hz;
  const double frac = turns - std::floor(turns);  // in [0, 1)
  double azimuth = -kTwoPi * frac;                // in (-2π, 0]
  if (azimuth < -kPi) azimuth += kTwoPi;
  return static_cast<float>(azimuth);
}

}  // namespace

// ---------------------------------------------------------------- VLP-16 --

Vlp16Model::Vlp16Model(double frame_rate_hz, double points_per_second)
    : frame_rate_hz_(frame_rate_hz) {
  if (!(frame_rate_hz_ > 0)) throw Error("sensor.frame_rate_hz: must be > 0");
  const double stretch =
      points_per_second > 0 ? (kVlp16Lasers / points_per_second) / kVlp16CycleS : 1.0;
  cycle_s_ = kVlp16CycleS * stretch;
  firing_s_ = kVlp16FiringS * stretch;
}

double Vlp16Model::RingElevationRad(int ring) { return (-15.0 + 2.0 * ring) * kDegToRad; }

std::vector<Beam> Vlp16Model::FrameBeams(int64_t frame_index) const {
  if (frame_index < 0) throw Error("Vlp16Model: frame index must be >= 0");
  const double frame_period_s = 1.0 / frame_rate_hz_;
  // Cycles starting in the frame, plus the one before: its last lasers may
  // fire after the frame start. Each firing is then kept only when its own
  // time lies in the frame, compared with the same products the next frame
  // uses, so a cycle split over a frame boundary is split exactly once.
  const EventRange cycles = FrameEventRange(frame_index, frame_period_s, cycle_s_);
  const double start_s = static_cast<double>(frame_index) * frame_period_s;
  const double end_s = static_cast<double>(frame_index + 1) * frame_period_s;
  std::vector<Beam> beams;
  beams.reserve(static_cast<size_t>(cycles.end - cycles.begin + 1) * kVlp16Lasers);
  for (int64_t c = std::max<int64_t>(cycles.begin - 1, 0); c < cycles.end; ++c) {
    for (int laser = 0; laser < kVlp16Lasers; ++laser) {
      const double t = static_cast<double>(c) * cycle_s_ + laser * firing_s_;
      if (t < start_s || t >= end_s) continue;
      const double elevation_deg = kVlp16LaserElevationDeg[laser];
      Beam beam;
      beam.azimuth_rad = SpinAzimuth(t, frame_rate_hz_);
      beam.elevation_rad = static_cast<float>(elevation_deg * kDegToRad);
      beam.time_offset_s = FrameTimeOffset(t, frame_index, frame_period_s);
      beam.ring = static_cast<uint16_t>((elevation_deg + 15) / 2);
      beams.push_back(beam);
    }
  }
  return beams;
}

// ---------------------------------------------------------------- OS1-64 --

Os1Model::Os1Model(double frame_rate_hz, double points_per_second)
    : frame_rate_hz_(frame_rate_hz), columns_(kOs1DatasheetColumns) {
  if (!(frame_rate_hz_ > 0)) throw Error("sensor.frame_rate_hz: must be > 0");
  if (points_per_second > 0) {
    columns_ = static_cast<int>(std::lround(points_per_second / (kOs1Beams * frame_rate_hz_)));
    if (columns_ < 1) {
      throw Error("sensor.points_per_second: gives no OS1-64 column per frame at " +
                  std::to_string(frame_rate_hz_) + " Hz");
    }
  }
}

double Os1Model::RingElevationRad(int ring) {
  return (kOs1HalfFovDeg - 2 * kOs1HalfFovDeg * ring / (kOs1Beams - 1)) * kDegToRad;
}

std::vector<Beam> Os1Model::FrameBeams(int64_t frame_index) const {
  if (frame_index < 0) throw Error("Os1Model: frame index must be >= 0");
  std::vector<Beam> beams;
  beams.reserve(static_cast<size_t>(columns_) * kOs1Beams);
  for (int column = 0; column < columns_; ++column) {
    // Exactly column / (columns · rate) from the frame start, as the Ouster
    // timestamps its columns.
    const double offset_s = static_cast<double>(column) / (columns_ * frame_rate_hz_);
    // Every frame is one whole revolution, so the azimuth depends on the
    // column alone.
    const float azimuth = SpinAzimuth(offset_s, frame_rate_hz_);
    for (int ring = 0; ring < kOs1Beams; ++ring) {
      Beam beam;
      beam.azimuth_rad = azimuth;
      beam.elevation_rad = static_cast<float>(RingElevationRad(ring));
      beam.time_offset_s = offset_s;
      beam.ring = static_cast<uint16_t>(ring);
      beams.push_back(beam);
    }
  }
  return beams;
}

}  // namespace forestinv::sim
