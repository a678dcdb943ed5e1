#include "forestinv/segment/geometric_segmenter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A hand-made plot on flat ground: a stem (radius 0.15 m, seen over half its
// circumference, 0–8 m), a thin stem (radius 0.04 m, seen all round, 0–5 m),
// and a crown (random points in a 1.5 m ball centred 6 m up, beside the stem).
struct Plot {
  PointCloud cloud;
  std::vector<SemanticClass> truth;
  std::vector<double> height_m;
};

Plot MakePlot() {
  Plot p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, 0.005);
  auto add = [&](const Eigen::Vector3d& x, SemanticClass c) {
    p.cloud.xyz.push_back(x);
    p.truth.push_back(c);
    p.height_m.push_back(x.z());
  };
  for (int i = 0; i < 20000; ++i) {
    add(Eigen::Vector3d(12 * unit(rng) - 6, 12 * unit(rng) - 6, noise(rng)), SemanticClass::kGround);
  }
  for (int i = 0; i < 16000; ++i) {
    const double a = kPi * unit(rng), z = 8 * unit(rng);
    add(Eigen::Vector3d(0.15 * std::cos(a) + noise(rng), 0.15 * std::sin(a) + noise(rng), z), SemanticClass::kTrunk);
  }
  for (int i = 0; i < 6000; ++i) {
    const double a = 2 * kPi * unit(rng), z = 5 * unit(rng);
    add(Eigen::Vector3d(3 + 0.04 * std::cos(a), -2 + 0.04 * std::sin(a), z), SemanticClass::kTrunk);
  }
  for (int i = 0; i < 15000; ++i) {
    Eigen::Vector3d d(2 * unit(rng) - 1, 2 * unit(rng) - 1, 2 * unit(rng) - 1);
    if (d.norm() > 1) continue;
    add(Eigen::Vector3d(1.8, 0, 6) + 1.5 * d, SemanticClass::kFoliage);
  }
  return p;
}

TEST(GeometricSegmenterTest, LabelsAHandMadePlot) {
  const Plot p = MakePlot();
  SegmentStats stats;
  const auto labels = SegmentGeometric(p.cloud, config::SegmentOptions(), &stats);
  ASSERT_EQ(labels.size(), p.cloud.size());
  int ground = 0, ground_ok = 0, band = 0, band_ok = 0, crown = 0, crown_ok = 0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const auto c = static_cast<SemanticClass>(labels[i]);
    if (p.truth[i] == SemanticClass::kGround) {
      ++ground;
      ground_ok += c == SemanticClass::kGround;
    } else if (p.truth[i] == SemanticClass::kTrunk && p.height_m[i] > 0.3 && p.height_m[i] < 6) {
      ++band;
      band_ok += c == SemanticClass::kTrunk;
    } else if (p.truth[i] == SemanticClass::kFoliage) {
      ++crown;
      crown_ok += c == SemanticClass::kFoliage;
    }
  }
  EXPECT_GE(ground_ok, 0.99 * ground);
  EXPECT_GE(band_ok, 0.95 * band);  // both stems, in the band
  EXPECT_GE(crown_ok, 0.97 * crown);
  EXPECT_GE(stats.trunk_pieces_kept, 2u);
  EXPECT_EQ(stats.points, p.cloud.size());
  size_t sum = 0;
  for (size_t n : stats.class_points) sum += n;
  EXPECT_EQ(sum, p.cloud.size());
}

// A short vertical patch (a leaf that happens to hang vertical) is not trunk:
// pieces must span trunk_min_span_m.
TEST(GeometricSegmenterTest, ShortVerticalPatchesAreNotTrunk) {
  const Plot p = MakePlot();
  PointCloud cloud;
  for (size_t i = 0; i < p.cloud.size(); ++i) {
    if (p.truth[i] != SemanticClass::kGround) continue;
    cloud.xyz.push_back(p.cloud.xyz[i]);
  }
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> unit(0, 1);
  const size_t first = cloud.size();
  for (int i = 0; i < 800; ++i) cloud.xyz.emplace_back(2 + 0.3 * unit(rng), 2, 2 + 0.4 * unit(rng));
  const auto labels = SegmentGeometric(cloud, config::SegmentOptions());
  for (size_t i = first; i < cloud.size(); ++i) EXPECT_NE(labels[i], static_cast<uint8_t>(SemanticClass::kTrunk));
}

TEST(GeometricSegmenterTest, EmptyCloudAndBadOptions) {
  SegmentStats stats;
  std::vector<float> h = {1.0f};
  EXPECT_TRUE(SegmentGeometric(PointCloud(), config::SegmentOptions(), &stats, &h).empty());
  EXPECT_TRUE(h.empty());
  EXPECT_EQ(stats.points, 0u);
  config::SegmentOptions bad;
  bad.trunk_max_height_m = 0;
  try {
    SegmentGeometric(MakePlot().cloud, bad);
    FAIL() << "bad options accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("segment.trunk_max_height_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::segment
