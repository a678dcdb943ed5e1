#include "forestinv/sim/lidar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/lidar_spinning.hpp"
#include "sim/ray_test_scenes.hpp"

namespace forestinv::sim {
namespace {

using testing::kPi;
constexpr double kDeg = kPi / 180;

config::SensorOptions Sensor(const std::string& model, double points_per_second = 0) {
  config::SensorOptions s;
  s.model = model;
  s.points_per_second = points_per_second;
  return s;
}

void ExpectTimesInFrame(const std::vector<Beam>& beams, double frame_rate_hz) {
  ASSERT_FALSE(beams.empty());
  for (size_t i = 0; i < beams.size(); ++i) {
    ASSERT_GE(beams[i].time_offset_s, 0.0);
    ASSERT_LT(beams[i].time_offset_s, 1.0 / frame_rate_hz);
    if (i > 0) {
      ASSERT_GE(beams[i].time_offset_s, beams[i - 1].time_offset_s) << "firing order";
    }
  }
}

TEST(LidarModelTest, FactoryNamesModelsAndRejectsUnknownOnes) {
  for (const std::string name : {"mid360", "vlp16", "os1-64"}) {
    EXPECT_EQ(MakeLidarModel(Sensor(name))->Name(), name);
  }
  try {
    MakeLidarModel(Sensor("hdl64"));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sensor.model"), std::string::npos) << e.what();
  }
}

TEST(LidarModelTest, FrameEventRangesTileTime) {
  for (double frame_period : {0.1, 1.0 / 15, 0.05}) {
    for (double event_period : {1.0 / 200000, 55.296e-6, 1.0 / 12345.678}) {
      for (int64_t k = 0; k < 200; k += 7) {
        const EventRange a = FrameEventRange(k, frame_period, event_period);
        const EventRange b = FrameEventRange(k + 1, frame_period, event_period);
        ASSERT_EQ(a.end, b.begin);
        EXPECT_GE(static_cast<double>(a.begin) * event_period,
                  static_cast<double>(k) * frame_period);
        EXPECT_LT(static_cast<double>(a.end - 1) * event_period,
                  static_cast<double>(k + 1) * frame_period);
      }
    }
  }
}

TEST(Vlp16Test, RingsElevationsAndFiringTiming) {
  const auto model = MakeLidarModel(Sensor("vlp16"));
  EXPECT_EQ(model->NumRings(), 16);
  EXPECT_NEAR(model->PointsPerSecond(), 16 / 55.296e-6, 1e-6);
  const std::vector<Beam> beams = model->FrameBeams(3);
  ExpectTimesInFrame(beams, 10);
  // 0.1 s / 55.296 µs = 1808.4 cycles of 16 firings.
  EXPECT_NEAR(static_cast<double>(beams.size()), 0.1 / 55.296e-6 * 16, 16);
  std::set<int> rings;
  for (const Beam& b : beams) {
    rings.insert(b.ring);
    ASSERT_NEAR(b.elevation_rad, (-15 + 2 * b.ring) * kDeg, 1e-6) << "ring " << b.ring;
  }
  EXPECT_EQ(rings.size(), 16u);
  EXPECT_EQ(*rings.begin(), 0);
  EXPECT_EQ(*rings.rbegin(), 15);
  // Within a cycle lasers fire 2.304 µs apart in ID order −15°, +1°, −13°, …
  size_t first = 0;
  while (beams[first].ring != 0) ++first;  // the first complete cycle
  for (int laser = 1; laser < 16; ++laser) {
    EXPECT_NEAR(beams[first + laser].time_offset_s - beams[first + laser - 1].time_offset_s,
                2.304e-6, 1e-10);
  }
  EXPECT_EQ(beams[first + 1].ring, 8);  // +1°
  EXPECT_EQ(beams[first + 2].ring, 1);  // −13°
  EXPECT_NEAR(beams[first + 16].time_offset_s - beams[first].time_offset_s, 55.296e-6, 1e-10);
  // Clockwise spin: 0.199° less azimuth per cycle at 10 Hz.
  double step = beams[first].azimuth_rad - beams[first + 16].azimuth_rad;
  EXPECT_NEAR(step / kDeg, 360 * 10 * 55.296e-6, 1e-4);
  // One revolution per frame.
  double swept = 0;
  for (size_t i = first + 16; i < beams.size(); i += 16) {
    double d = beams[i - 16].azimuth_rad - beams[i].azimuth_rad;
    if (d < 0) d += 2 * kPi;
    swept += d;
  }
  EXPECT_NEAR(swept / (2 * kPi), 1.0, 0.002);
}

TEST(Vlp16Test, ConsecutiveFramesContinueTheFiringSequence) {
  const auto model = MakeLidarModel(Sensor("vlp16"));
  for (int64_t k : {0, 1, 5, 99}) {
    const std::vector<Beam> a = model->FrameBeams(k);
    const std::vector<Beam> b = model->FrameBeams(k + 1);
    const double gap = (0.1 + b.front().time_offset_s) - a.back().time_offset_s;
    // The next firing: 2.304 µs on, or the 18.432 µs recharge + 2.304 µs.
    const bool next_laser = std::abs(gap - 2.304e-6) < 1e-9;
    const bool next_cycle = std::abs(gap - (55.296e-6 - 15 * 2.304e-6)) < 1e-9;
    EXPECT_TRUE(next_laser || next_cycle) << "frame " << k << " gap " << gap;
  }
}

TEST(Vlp16Test, PointsPerSecondStretchesTheCycle) {
  const auto half = MakeLidarModel(Sensor("vlp16", 8 / 55.296e-6));
  const std::vector<Beam> beams = half->FrameBeams(0);
  EXPECT_NEAR(static_cast<double>(beams.size()), 0.1 / 55.296e-6 * 8, 16);
  EXPECT_NEAR(beams[1].time_offset_s - beams[0].time_offset_s, 2 * 2.304e-6, 1e-10);
  // 20 Hz: half a revolution's worth of firings per frame, still one revolution.
  config::SensorOptions fast = Sensor("vlp16");
  fast.frame_rate_hz = 20;
  const std::vector<Beam> fast_beams = MakeLidarModel(fast)->FrameBeams(0);
  EXPECT_NEAR(static_cast<double>(fast_beams.size()), 0.05 / 55.296e-6 * 16, 16);
  ExpectTimesInFrame(fast_beams, 20);
  EXPECT_NEAR(fast_beams[0].azimuth_rad - fast_beams[16].azimuth_rad,
              2 * 360 * 10 * 55.296e-6 * kDeg, 1e-5);
}

TEST(Os1Test, ColumnsRingsAndTiming) {
  const auto model = MakeLidarModel(Sensor("os1-64"));
  EXPECT_EQ(model->NumRings(), 64);
  const std::vector<Beam> beams = model->FrameBeams(7);
  ASSERT_EQ(beams.size(), 1024u * 64u);
  ExpectTimesInFrame(beams, 10);
  for (size_t i = 0; i < beams.size(); ++i) {
    const int column = static_cast<int>(i / 64);
    const int ring = static_cast<int>(i % 64);
    ASSERT_EQ(beams[i].ring, ring);
    ASSERT_DOUBLE_EQ(beams[i].time_offset_s, column / (1024.0 * 10.0));
    ASSERT_NEAR(beams[i].elevation_rad, (16.6 - 33.2 * ring / 63) * kDeg, 1e-6);
  }
  EXPECT_NEAR(beams[64].azimuth_rad, -2 * kPi / 1024, 1e-6) << "clockwise";
}

TEST(Os1Test, PointsPerSecondSetsColumns) {
  const auto model = MakeLidarModel(Sensor("os1-64", 64 * 512 * 10));
  EXPECT_EQ(model->FrameBeams(0).size(), 512u * 64u);
  EXPECT_EQ(dynamic_cast<const Os1Model&>(*model).Columns(), 512);
}

// Share of 1° × 1° cells of the MID360 field of view hit by the beams.
double Coverage(const std::vector<Beam>& beams) {
  constexpr int kAz = 360, kEl = 59;
  std::vector<char> hit(kAz * kEl, 0);
  for (const Beam& b : beams) {
    const int a = std::min(kAz - 1, static_cast<int>((b.azimuth_rad + kPi) / kDeg));
    const int e = std::min(kEl - 1, std::max(0, static_cast<int>((b.elevation_rad / kDeg) + 7)));
    hit[a * kEl + e] = 1;
  }
  int n = 0;
  for (char h : hit) n += h;
  return static_cast<double>(n) / hit.size();
}

TEST(Mid360Test, FieldOfViewRateAndLines) {
  const auto model = MakeLidarModel(Sensor("mid360"));
  EXPECT_EQ(model->NumRings(), 4);
  const std::vector<Beam> beams = model->FrameBeams(2);
  EXPECT_EQ(beams.size(), 20000u);
  ExpectTimesInFrame(beams, 10);
  std::vector<int> per_line(4, 0);
  float min_el = 10, max_el = -10;
  for (const Beam& b : beams) {
    ASSERT_LT(b.ring, 4);
    ++per_line[b.ring];
    min_el = std::min(min_el, b.elevation_rad);
    max_el = std::max(max_el, b.elevation_rad);
    ASSERT_GE(b.azimuth_rad, -kPi - 1e-6);
    ASSERT_LT(b.azimuth_rad, kPi + 1e-6);
  }
  for (int n : per_line) EXPECT_EQ(n, 5000);
  EXPECT_GE(min_el, -7 * kDeg - 1e-6);
  EXPECT_LE(max_el, 52 * kDeg + 1e-6);
  EXPECT_LT(min_el, -5 * kDeg) << "the pattern reaches the bottom of the FoV";
  EXPECT_GT(max_el, 50 * kDeg) << "and the top";
  EXPECT_EQ(MakeLidarModel(Sensor("mid360", 100000))->FrameBeams(0).size(), 10000u);
  config::SensorOptions fast = Sensor("mid360");
  fast.frame_rate_hz = 20;
  const std::vector<Beam> fast_beams = MakeLidarModel(fast)->FrameBeams(3);
  EXPECT_EQ(fast_beams.size(), 10000u);
  ExpectTimesInFrame(fast_beams, 20);
}

TEST(Mid360Test, CoverageFillsInOverFrames) {
  const auto model = MakeLidarModel(Sensor("mid360"));
  std::vector<Beam> one = model->FrameBeams(0);
  std::vector<Beam> ten;
  for (int64_t k = 0; k < 10; ++k) {
    const std::vector<Beam> f = model->FrameBeams(k);
    ten.insert(ten.end(), f.begin(), f.end());
  }
  const double c1 = Coverage(one), c10 = Coverage(ten);
  EXPECT_LT(c1, 0.75);
  EXPECT_GT(c10, 0.97);
  EXPECT_GT(c10, c1 + 0.2);
  // Non-repetitive: no later frame retraces frame 0's first beams.
  for (int64_t k : {1, 10, 100, 1000}) {
    const std::vector<Beam> later = model->FrameBeams(k);
    EXPECT_GT(std::abs(later[0].azimuth_rad - one[0].azimuth_rad) +
                  std::abs(later[0].elevation_rad - one[0].elevation_rad),
              1e-3)
        << "frame " << k;
  }
}

TEST(SensorOptionsTest, CheckRejectsBadValuesNamingTheKey) {
  std::string why;
  EXPECT_TRUE(config::SensorOptions{}.Check(&why)) << why;
  const auto rejects = [](const std::string& key, auto mutate) {
    config::SensorOptions s;
    mutate(s);
    std::string reason;
    EXPECT_FALSE(s.Check(&reason)) << key;
    EXPECT_EQ(reason.rfind(key + ":", 0), 0u) << reason;
  };
  rejects("model", [](auto& s) { s.model = "hdl32"; });
  rejects("frame_rate_hz", [](auto& s) { s.frame_rate_hz = 0; });
  rejects("frame_rate_hz", [](auto& s) { s.frame_rate_hz = std::nan(""); });
  rejects("points_per_second", [](auto& s) { s.points_per_second = -1; });
  rejects("points_per_second", [](auto& s) {
    s.model = "os1-64";
    s.points_per_second = 100;  // < 64 rings × 10 Hz
  });
  rejects("min_range_m", [](auto& s) { s.min_range_m = -0.1; });
  rejects("max_range_m", [](auto& s) { s.max_range_m = s.min_range_m; });
  rejects("range_noise_m", [](auto& s) { s.range_noise_m = -0.01; });
  rejects("dropout_probability", [](auto& s) { s.dropout_probability = 1.0; });
  rejects("beam_divergence_mrad", [](auto& s) { s.beam_divergence_mrad = -1; });
  rejects("imu_from_lidar_xyz_qxyzw", [](auto& s) { s.imu_from_lidar_xyz_qxyzw[6] = 0.5; });
  rejects("imu_from_lidar_xyz_qxyzw", [](auto& s) { s.imu_from_lidar_xyz_qxyzw[0] = INFINITY; });
  rejects("lidar_time_offset_s", [](auto& s) { s.lidar_time_offset_s = 5; });
  config::SensorOptions rotated;
  rotated.imu_from_lidar_xyz_qxyzw = {0, 0, 0, 0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  EXPECT_TRUE(rotated.Check(&why)) << why;
  // MakeLidarModel checks too and names the section.
  config::SensorOptions bad;
  bad.frame_rate_hz = -1;
  try {
    MakeLidarModel(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("sensor.frame_rate_hz:", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::sim
