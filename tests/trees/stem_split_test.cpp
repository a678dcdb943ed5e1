#include "forestinv/trees/stem_split.hpp"

#include <gtest/gtest.h>

#include <map>
#include <numeric>
#include <random>

#include "trees/cluster_test_points.hpp"

namespace forestinv::trees {
namespace {

using cluster_testing::Cylinder;

std::vector<uint32_t> All(const PointCloud& map) {
  std::vector<uint32_t> idx(map.size());
  std::iota(idx.begin(), idx.end(), 0u);
  return idx;
}

Cylinder Stem(double x, double y, double radius_m) {
  Cylinder c;
  c.base_m = Eigen::Vector3d(x, y, 0);
  c.radius_m = radius_m;
  c.height_from_m = 0.5;
  c.height_to_m = 3.0;
  return c;
}

// Share of each part's points drawn from its majority cylinder, worst part.
double WorstPurity(const PointCloud& map, const StemSplit& split) {
  const auto& truth = map.Field("truth");
  double worst = 1;
  for (const auto& part : split.parts) {
    std::map<int, size_t> count;
    for (uint32_t i : part) ++count[static_cast<int>(truth[i])];
    size_t best = 0;
    for (const auto& [t, n] : count) best = std::max(best, n);
    worst = std::min(worst, static_cast<double>(best) / static_cast<double>(part.size()));
  }
  return worst;
}

TEST(StemSplitTest, TwoTouchingStemsSplitIntoTwo) {
  std::mt19937_64 rng(1);
  PointCloud map = cluster_testing::EmptyMap();
  // Centres 25 cm apart, surfaces 4 cm apart: closer than ε, one DBSCAN cluster.
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.10), 0, &rng);
  cluster_testing::AddCylinder(&map, Stem(0.25, 0.0, 0.11), 1, &rng);
  const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
  ASSERT_EQ(split.parts.size(), 2u);
  EXPECT_GT(WorstPurity(map, split), 0.98);
  EXPECT_GE(split.votes, 8);
  EXPECT_EQ(split.votes, split.tested_slices);
}

TEST(StemSplitTest, TwoLeaningStemsSeenFromOneSideSplit) {
  std::mt19937_64 rng(2);
  PointCloud map = cluster_testing::EmptyMap();
  Cylinder a = Stem(0, 0, 0.12), b = Stem(0.27, 0.03, 0.12);
  a.axis = cluster_testing::Leaning(5, 0);
  b.axis = cluster_testing::Leaning(5, 20);
  // Seen from the south (−y), the common case from a path beside them.
  a.arc_start_deg = b.arc_start_deg = 180;
  a.arc_span_deg = b.arc_span_deg = 200;
  cluster_testing::AddCylinder(&map, a, 0, &rng);
  cluster_testing::AddCylinder(&map, b, 1, &rng);
  const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
  ASSERT_EQ(split.parts.size(), 2u);
  EXPECT_GT(WorstPurity(map, split), 0.95);
}

TEST(StemSplitTest, ThreeStemsInARowSplitIntoThree) {
  std::mt19937_64 rng(3);
  PointCloud map = cluster_testing::EmptyMap();
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.10), 0, &rng);
  cluster_testing::AddCylinder(&map, Stem(0.24, 0, 0.10), 1, &rng);
  cluster_testing::AddCylinder(&map, Stem(0.48, 0.02, 0.10), 2, &rng);
  const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
  ASSERT_EQ(split.parts.size(), 3u);
  EXPECT_GT(WorstPurity(map, split), 0.95);
}

TEST(StemSplitTest, SingleStemsStayWhole) {
  // Whole, half-seen, thin, thick, leaning, elliptic-ish (noisy): never split.
  struct Case {
    double radius_m, arc_span_deg, lean_deg, noise_m;
  };
  int seed = 10;
  for (const Case& k : {Case{0.15, 360, 0, 0.005}, Case{0.15, 150, 0, 0.005}, Case{0.05, 360, 0, 0.005},
                        Case{0.35, 120, 0, 0.01}, Case{0.12, 360, 15, 0.005}, Case{0.2, 200, 5, 0.015}}) {
    std::mt19937_64 rng(static_cast<uint64_t>(seed++));
    PointCloud map = cluster_testing::EmptyMap();
    Cylinder c = Stem(3, 4, k.radius_m);
    c.arc_span_deg = k.arc_span_deg;
    c.axis = cluster_testing::Leaning(k.lean_deg, 70);
    c.noise_m = k.noise_m;
    cluster_testing::AddCylinder(&map, c, 0, &rng);
    const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
    EXPECT_EQ(split.parts.size(), 1u) << "radius " << k.radius_m << " arc " << k.arc_span_deg;
    EXPECT_GT(split.tested_slices, 5);
  }
}

TEST(StemSplitTest, OneSliceWithABranchStubDoesNotSplit) {
  std::mt19937_64 rng(4);
  PointCloud map = cluster_testing::EmptyMap();
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.15), 0, &rng);
  // A short horizontal stub at 1.3 m: it crosses one slice only.
  Cylinder stub;
  stub.base_m = Eigen::Vector3d(0.15, 0, 1.3);
  stub.axis = cluster_testing::Leaning(80, 0);
  stub.radius_m = 0.04;
  stub.height_from_m = 0.0;
  stub.height_to_m = 0.05;
  cluster_testing::AddCylinder(&map, stub, 1, &rng);
  const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
  EXPECT_EQ(split.parts.size(), 1u);
  EXPECT_LE(split.votes, 1);
}

TEST(StemSplitTest, EmptyAndSparseClusters) {
  PointCloud map = cluster_testing::EmptyMap();
  EXPECT_TRUE(SplitTouchingStems(map.xyz, map.Field("height_m"), {}, config::ClusterOptions()).parts.empty());
  std::mt19937_64 rng(5);
  Cylinder sparse = Stem(0, 0, 0.1);
  sparse.density_per_m2 = 20;  // no slice reaches split_min_slice_points
  cluster_testing::AddCylinder(&map, sparse, 0, &rng);
  const StemSplit split = SplitTouchingStems(map.xyz, map.Field("height_m"), All(map), config::ClusterOptions());
  EXPECT_EQ(split.parts.size(), 1u);
  EXPECT_EQ(split.tested_slices, 0);
}

}  // namespace
}  // namespace forestinv::trees
