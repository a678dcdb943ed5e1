#include "forestinv/segment/debris.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/ground_filter.hpp"

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);
constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
constexpr uint8_t kFoliage = static_cast<uint8_t>(SemanticClass::kFoliage);
constexpr uint8_t kOther = static_cast<uint8_t>(SemanticClass::kOther);

enum Kind { kBare, kLog, kRock, kGrass, kPebble, kStemFoot };

// An 8 × 8 m plot on a plane tilted by `slope_deg` (the ground at
// (x, y) is z = tan(slope)·x), sampled as a range-noisy map (σ 1 cm) at
// about 400 points/m², everything labelled ground as a network would hand it
// on — but for a stem's foot (trunk) and the leaves of the grass (foliage
// when `grass_is_foliage`). What the test knows is each point's kind.
struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<uint8_t> labels;
  std::vector<int> kind;
  double slope = 0;
  double Ground(double x) const { return std::tan(slope) * x; }
  void Add(double x, double y, double above, uint8_t label, int k, std::mt19937_64* rng) {
    std::normal_distribution<double> noise(0, 0.01);
    points.emplace_back(x, y, Ground(x) + above + noise(*rng));
    labels.push_back(label);
    kind.push_back(k);
  }
};

// A log of radius 0.1 m and 3 m along y at x = −2, 30 % sunk (its top 17 cm up);
// a rock of radius 0.35 m, flattened to 0.6, at (1.5, 1.5); a 1 m² patch of
// grass at (1.5, −2): blades up to 20 cm among which the ground shows; a
// pebble of 4 cm radius at (−1, 2.5); a stem's foot of radius 0.2 m at (2.5, 3).
Scene Plot(double slope_deg, bool grass_is_foliage) {
  Scene s;
  s.slope = slope_deg * kPi / 180;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const double log_r = 0.1, log_sink = 0.3 * log_r;
  const Eigen::Vector2d rock(1.5, 1.5), pebble(-1, 2.5), stem(2.5, 3);
  const double rock_r = 0.35, rock_flat = 0.6, pebble_r = 0.04, stem_r = 0.2;
  for (int i = 0; i < 8 * 8 * 400; ++i) {
    const double x = 8 * u(rng) - 4, y = 8 * u(rng) - 4;
    // Under the log, the rock, the pebble and the stem there is no ground to see.
    const double dx_log = x + 2;
    if (std::abs(dx_log) < log_r && std::abs(y) < 1.5) {
      const double top = std::sqrt(log_r * log_r - dx_log * dx_log);
      s.Add(x, y, log_r - log_sink + top, kGround, kLog, &rng);
      continue;
    }
    const Eigen::Vector2d p(x, y);
    const double d_rock = (p - rock).norm();
    if (d_rock < rock_r) {
      const double top = rock_flat * std::sqrt(rock_r * rock_r - d_rock * d_rock);
      s.Add(x, y, 0.2 * rock_flat * rock_r + top, kGround, kRock, &rng);
      continue;
    }
    const double d_pebble = (p - pebble).norm();
    if (d_pebble < pebble_r) {
      s.Add(x, y, std::sqrt(pebble_r * pebble_r - d_pebble * d_pebble), kGround, kPebble, &rng);
      continue;
    }
    if ((p - stem).norm() < stem_r) continue;
    s.Add(x, y, 0, kGround, kBare, &rng);
  }
  // The grass: blades in the metre square, a third of the ground between them seen.
  for (int i = 0; i < 1200; ++i) {
    const double x = 1 + u(rng), y = -2.5 + u(rng);
    s.Add(x, y, 0.2 * u(rng), grass_is_foliage ? kFoliage : kGround, kGrass, &rng);
  }
  // The stem's foot: its bark from the ground to 0.5 m.
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * kPi * u(rng), z = 0.5 * u(rng);
    s.Add(stem.x() + stem_r * std::cos(a), stem.y() + stem_r * std::sin(a), z, kTrunk, kStemFoot, &rng);
  }
  return s;
}

struct Outcome {
  double debris_found = 0;   // share of the log's and rock's points higher than 2 cm made other
  double bare_as_other = 0;  // share of the bare ground made other
  size_t pebble_as_other = 0, grass_as_other = 0, stem_changed = 0;
  DebrisStats stats;
};

Outcome MarkPlot(const Scene& s, const DebrisOptions& options = {}) {
  const config::SegmentOptions segment;
  const std::vector<float> height = FilterGround(s.points, segment).height_above_ground_m;
  std::vector<uint8_t> labels = s.labels;
  Outcome o;
  o.stats = MarkDebris(s.points, height, options, &labels);
  size_t debris = 0, debris_found = 0, bare = 0, bare_other = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const bool other = labels[i] == kOther;
    const double above = s.points[i].z() - s.Ground(s.points[i].x());
    switch (s.kind[i]) {
      case kLog:
      case kRock:
        if (above > 0.02) {
          ++debris;
          debris_found += other;
        }
        break;
      case kBare:
        ++bare;
        bare_other += other;
        break;
      case kPebble: o.pebble_as_other += other; break;
      case kGrass: o.grass_as_other += other; break;
      case kStemFoot: o.stem_changed += labels[i] != kTrunk; break;
    }
  }
  o.debris_found = static_cast<double>(debris_found) / debris;
  o.bare_as_other = static_cast<double>(bare_other) / bare;
  return o;
}

TEST(DebrisTest, FindsALogAndARockOnFlatGroundAndLeavesTheRestAlone) {
  const Outcome o = MarkPlot(Plot(0, true));
  EXPECT_GE(o.debris_found, 0.9);
  EXPECT_LE(o.bare_as_other, 0.005);
  EXPECT_EQ(o.pebble_as_other, 0u);  // 50 cm² from above: below min_area_m2
  EXPECT_EQ(o.grass_as_other, 0u);   // foliage is not a candidate
  EXPECT_EQ(o.stem_changed, 0u);     // nor is trunk
  EXPECT_GE(o.stats.pieces_kept, 2u);
}

TEST(DebrisTest, FollowsASteepSlope) {
  // 25°: the ground rises 3.7 m across the plot; the fine surface is planes.
  const Outcome o = MarkPlot(Plot(25, true));
  EXPECT_GE(o.debris_found, 0.9);
  EXPECT_LE(o.bare_as_other, 0.005);
}

TEST(DebrisTest, GrassCalledGroundIsNotDebrisWhereTheGroundShowsThrough) {
  // The network may call short grass ground; among its blades the ground is
  // seen, so its columns are not raised.
  const Outcome o = MarkPlot(Plot(0, false));
  EXPECT_LE(o.grass_as_other, 60u);  // of 1200 blade points: a column or two where no ground showed
  EXPECT_GE(o.debris_found, 0.9);
}

TEST(DebrisTest, SmallestAreaIsAnOption) {
  DebrisOptions options;
  options.min_area_m2 = 0.35;  // between the rock's raised columns (0.25-0.3 m²) and the log's (over 0.4 m²)
  const Outcome o = MarkPlot(Plot(0, true), options);
  EXPECT_EQ(o.stats.pieces_kept, 1u);
}

TEST(DebrisTest, HeightsNotOverTheSurfaceAreLeftAlone) {
  Scene s = Plot(0, true);
  std::vector<float> height(s.points.size(), NAN);  // no provisional ground anywhere
  std::vector<uint8_t> labels = s.labels;
  const DebrisStats stats = MarkDebris(s.points, height, {}, &labels);
  EXPECT_EQ(stats.candidates, 0u);
  EXPECT_EQ(labels, s.labels);
  std::vector<Eigen::Vector3d> none;
  std::vector<float> no_height;
  std::vector<uint8_t> no_labels;
  EXPECT_EQ(MarkDebris(none, no_height, {}, &no_labels).points_relabelled, 0u);
}

TEST(DebrisTest, RejectsBadInput) {
  Scene s = Plot(0, true);
  std::vector<float> height(s.points.size() - 1, 0.f);
  EXPECT_THROW(MarkDebris(s.points, height, {}, &s.labels), Error);
  height.assign(s.points.size(), 0.f);
  DebrisOptions bad;
  bad.min_height_m = 0;
  EXPECT_THROW(MarkDebris(s.points, height, bad, &s.labels), Error);
  bad = {};
  bad.max_height_m = bad.min_height_m;
  EXPECT_THROW(MarkDebris(s.points, height, bad, &s.labels), Error);
  config::SegmentOptions options;
  options.debris_min_area_m2 = -1;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("debris_min_area_m2"), std::string::npos);
}

}  // namespace
}  // namespace forestinv::segment
