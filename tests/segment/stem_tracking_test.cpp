#include "forestinv/segment/stem_tracking.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <random>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);
constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
constexpr uint8_t kFoliage = static_cast<uint8_t>(SemanticClass::kFoliage);

// Flat ground at z = 0 (height = z). What a segmenter hands on: the stem's
// bark is trunk below 5 m and foliage above, where the crown begins.
struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<float> height;
  std::vector<uint8_t> labels;
  std::vector<int> kind;  // 0 ground, 1 stem, 2 crown
  void Add(const Eigen::Vector3d& p, uint8_t label, int k) {
    points.push_back(p);
    height.push_back(static_cast<float>(p.z()));
    labels.push_back(label);
    kind.push_back(k);
  }
};

// A leaning, tapering stem seen from one side (210° of its bark), 12 m tall,
// inside a crown of scattered leaves from 5 m up; ground around it.
Scene LeaningStemInACrown() {
  Scene s;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.005);
  auto axis = [](double z) { return Eigen::Vector2d(0.05 * z, -0.03 * z); };
  auto radius = [](double z) { return 0.18 - 0.01 * z; };
  for (int i = 0; i < 5000; ++i) {
    const double z = 12 * u(rng), a = (1.2 * u(rng) - 0.6) * kPi, r = radius(z) + noise(rng);
    const Eigen::Vector2d c = axis(z) + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    s.Add({c.x(), c.y(), z}, z < 5 ? kTrunk : kFoliage, 1);
  }
  for (int i = 0; i < 20000; ++i) {
    const double z = 5 + 7 * u(rng), a = 2 * kPi * u(rng), d = 2.5 * std::sqrt(u(rng));
    if (d < radius(z) + 0.03) continue;  // leaves are outside the stem
    const Eigen::Vector2d c = axis(z) + d * Eigen::Vector2d(std::cos(a), std::sin(a));
    s.Add({c.x(), c.y(), z}, kFoliage, 2);
  }
  for (int i = 0; i < 3000; ++i) s.Add({6 * u(rng) - 3, 6 * u(rng) - 3, noise(rng)}, kGround, 0);
  return s;
}

TEST(StemTrackingTest, FollowsALeaningStemUpThroughTheCrown) {
  Scene s = LeaningStemInACrown();
  const StemTrackingStats stats = TrackStems(s.points, s.height, StemTrackingOptions{}, &s.labels);
  size_t stem_above = 0, found_above = 0, crown_made_trunk = 0, ground_made_trunk = 0, below_10 = 0, found_below_10 = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const bool trunk = s.labels[i] == kTrunk;
    if (s.kind[i] == 1 && s.points[i].z() >= 5) {
      ++stem_above;
      found_above += trunk;
      if (s.points[i].z() < 10) {
        ++below_10;
        found_below_10 += trunk;
      }
    }
    crown_made_trunk += s.kind[i] == 2 && trunk;
    ground_made_trunk += s.kind[i] == 0 && trunk;
  }
  std::printf("%zu slabs up to %.1f m; bark above 5 m %zu of %zu (below 10 m %zu of %zu); %zu leaves made trunk\n",
              stats.slabs_accepted, stats.highest_circle_m, found_above, stem_above, found_below_10, below_10,
              crown_made_trunk);
  EXPECT_EQ(stats.stems, 1u);
  EXPECT_GE(stats.highest_circle_m, 10.0);
  // Nearly all the bark up to 10 m, most of it to the top (0.06 m radius at 12 m).
  EXPECT_GE(static_cast<double>(found_below_10) / below_10, 0.95) << found_below_10 << " of " << below_10;
  EXPECT_GE(static_cast<double>(found_above) / stem_above, 0.85) << found_above << " of " << stem_above;
  // Leaves become trunk only where they touch the bark: a few in a thousand.
  EXPECT_LE(crown_made_trunk, stats.points_relabelled / 50) << crown_made_trunk << " leaves made trunk";
  EXPECT_EQ(ground_made_trunk, 0u);
  EXPECT_EQ(stats.points_relabelled, found_above + crown_made_trunk);
}

// `count` points on a vertical stem of 0.15 m round the z axis from 0 to
// `height`, labelled label_at(z).
template <class LabelAt>
void AddUprightStem(Scene* s, std::mt19937_64* rng, int count, double height, LabelAt label_at) {
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < count; ++i) {
    const double z = height * u(*rng), a = 2 * kPi * u(*rng);
    s->Add({0.15 * std::cos(a), 0.15 * std::sin(a), z}, label_at(z), 1);
  }
}

TEST(StemTrackingTest, ADenseBallOfLeavesOnAStumpIsNotAStem) {
  // A 3 m stem that ends in a ball of leaves filling the space where it
  // would go on: circles there have leaves inside, so nothing is tracked.
  Scene s;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  AddUprightStem(&s, &rng, 1500, 3.0, [](double) { return kTrunk; });
  size_t ball = 0;
  while (ball < 30000) {
    const Eigen::Vector3d p(2 * u(rng) - 1, 2 * u(rng) - 1, 3.05 + 2 * u(rng));
    if ((p - Eigen::Vector3d(0, 0, 4.05)).norm() > 1) continue;
    s.Add(p, kFoliage, 2);
    ++ball;
  }
  const StemTrackingStats stats = TrackStems(s.points, s.height, StemTrackingOptions{}, &s.labels);
  EXPECT_EQ(stats.stems, 1u);
  EXPECT_EQ(stats.highest_circle_m, 0.0);  // no circle above the stump (down to the ground there are)
  EXPECT_EQ(stats.points_relabelled, 0u);
}

TEST(StemTrackingTest, FollowsTheStemDownToTheGroundThroughItsFlare) {
  // A stem whose foot (the last 30 cm, flaring out by a third) a segmenter
  // called ground and leaves; litter around it is ground.
  Scene s;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> noise(0, 0.004);
  auto radius = [](double z) { return 0.15 * (1 + 0.33 * std::exp(-z / 0.1)); };
  for (int i = 0; i < 6000; ++i) {
    const double z = 4 * u(rng), a = 2 * kPi * u(rng), r = radius(z) + noise(rng);
    s.Add({1 + r * std::cos(a), 2 + r * std::sin(a), z}, z < 0.12 ? kGround : z < 0.3 ? kFoliage : kTrunk, 1);
  }
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d p(1 + 4 * u(rng) - 2, 2 + 4 * u(rng) - 2, noise(rng));
    if ((p.head<2>() - Eigen::Vector2d(1, 2)).norm() > 0.25) s.Add(p, kGround, 0);
  }
  const StemTrackingStats stats = TrackStems(s.points, s.height, StemTrackingOptions{}, &s.labels);
  size_t foot = 0, found = 0, litter_made_trunk = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (s.kind[i] == 1 && s.points[i].z() >= 0.03 && s.points[i].z() < 0.3) {
      ++foot;
      found += s.labels[i] == kTrunk;
    }
    litter_made_trunk += s.kind[i] == 0 && s.labels[i] == kTrunk;
  }
  std::printf("foot: %zu of %zu points made trunk, %zu litter points\n", found, foot, litter_made_trunk);
  EXPECT_EQ(stats.stems, 1u);
  EXPECT_GE(static_cast<double>(found) / foot, 0.8);
  EXPECT_EQ(litter_made_trunk, 0u);
}

TEST(StemTrackingTest, AFootInsideAShrubIsLeftAlone) {
  // The stem stands in a shrub up to 1.3 m whose leaves press against the
  // bark: followed down, the leaves would become trunk with it (and fatten
  // the breast-height slices), so the foot keeps its labels.
  Scene s;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0, 1);
  AddUprightStem(&s, &rng, 1500, 4.0, [](double z) { return z < 1.3 ? kFoliage : kTrunk; });
  for (int i = 0; i < 8000; ++i) {
    const double z = 1.3 * u(rng), a = 2 * kPi * u(rng), d = 0.16 + 0.8 * u(rng);
    s.Add({d * std::cos(a), d * std::sin(a), z}, kFoliage, 2);
  }
  const std::vector<uint8_t> before = s.labels;
  const StemTrackingStats stats = TrackStems(s.points, s.height, StemTrackingOptions{}, &s.labels);
  size_t changed_below = 0;
  for (size_t i = 0; i < s.points.size(); ++i) changed_below += s.points[i].z() < 1.2 && s.labels[i] != before[i];
  std::printf("%zu slabs, %zu points below 1.2 m relabelled\n", stats.slabs_accepted, changed_below);
  EXPECT_EQ(stats.stems, 1u);
  EXPECT_EQ(changed_below, 0u);
}

TEST(StemTrackingTest, NoTrunkNoStems) {
  Scene s = LeaningStemInACrown();
  for (auto& l : s.labels) {
    if (l == kTrunk) l = kFoliage;
  }
  const std::vector<uint8_t> before = s.labels;
  const StemTrackingStats stats = TrackStems(s.points, s.height, StemTrackingOptions{}, &s.labels);
  EXPECT_EQ(stats.stems, 0u);
  EXPECT_EQ(s.labels, before);
}

TEST(StemTrackingTest, SameLabelsOnOneAndTwoThreads) {
  // Two stems side by side, so two tracks run at once on two threads.
  Scene a = LeaningStemInACrown();
  Scene b = LeaningStemInACrown();
  for (size_t i = 0; i < b.points.size(); ++i) a.Add(b.points[i] + Eigen::Vector3d(8, 0, 0), b.labels[i], b.kind[i]);
  std::vector<uint8_t> one = a.labels, two = a.labels;
  tbb::task_arena(1).execute([&] { TrackStems(a.points, a.height, StemTrackingOptions{}, &one); });
  tbb::task_arena(2).execute([&] { TrackStems(a.points, a.height, StemTrackingOptions{}, &two); });
  EXPECT_EQ(one, two);
  EXPECT_NE(one, a.labels);
}

TEST(StemTrackingTest, MismatchedSizesAndBadOptionsAreErrors) {
  Scene s = LeaningStemInACrown();
  std::vector<float> short_heights(s.height.begin(), s.height.end() - 1);
  EXPECT_THROW(TrackStems(s.points, short_heights, StemTrackingOptions{}, &s.labels), Error);
  StemTrackingOptions o;
  o.slice_m = 0;
  EXPECT_THROW(TrackStems(s.points, s.height, o, &s.labels), Error);
}

}  // namespace
}  // namespace forestinv::segment
