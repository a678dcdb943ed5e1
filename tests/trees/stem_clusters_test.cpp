#include "forestinv/trees/stem_clusters.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>
#include <random>

#include "forestinv/core/error.hpp"
#include "trees/cluster_test_points.hpp"

namespace forestinv::trees {
namespace {

using cluster_testing::Cylinder;
using ::testing::HasSubstr;

Cylinder Stem(double x, double y, double radius_m, double lean_deg = 0, double azimuth_deg = 0) {
  Cylinder c;
  c.base_m = Eigen::Vector3d(x, y, 0);
  c.axis = cluster_testing::Leaning(lean_deg, azimuth_deg);
  c.radius_m = radius_m;
  c.height_from_m = 0.0;
  c.height_to_m = 4.0;
  return c;
}

// Per stem, the truth cylinder most of its points come from and that share.
std::pair<int, double> Majority(const PointCloud& map, const StemCluster& s) {
  const auto& truth = map.Field("truth");
  std::map<int, size_t> count;
  for (uint32_t i : s.point_indices) ++count[static_cast<int>(truth[i])];
  auto best = count.begin();
  for (auto it = count.begin(); it != count.end(); ++it) {
    if (it->second > best->second) best = it;
  }
  return {best->first, static_cast<double>(best->second) / static_cast<double>(s.point_indices.size())};
}

// Five stems (two leaning), ground, foliage around them and sparse trunk-labelled
// clutter over a 10 × 10 m plot, on ground at 120 m.
PointCloud FiveStemPlot(std::vector<Cylinder>* stems) {
  std::mt19937_64 rng(11);
  PointCloud map = cluster_testing::EmptyMap();
  *stems = {Stem(7.0, 2.0, 0.12), Stem(1.0, 8.0, 0.2, 10, 30), Stem(4.0, 5.0, 0.08), Stem(2.5, 1.5, 0.15, 15, 200),
            Stem(8.5, 8.0, 0.1)};
  const double ground = 120.0;
  for (size_t k = 0; k < stems->size(); ++k) cluster_testing::AddCylinder(&map, (*stems)[k], int(k), &rng, ground);
  cluster_testing::AddClutter(&map, {0, 0, -0.05}, {10, 10, 0.05}, 20000, SemanticClass::kGround, &rng, ground);
  cluster_testing::AddClutter(&map, {0, 0, 0}, {10, 10, 4}, 20000, SemanticClass::kFoliage, &rng, ground);
  // Trunk-labelled clutter: mislabelled returns, too sparse to make a core point.
  cluster_testing::AddClutter(&map, {0, 0, 0}, {10, 10, 4}, 400, SemanticClass::kTrunk, &rng, ground);
  return map;
}

TEST(StemClustersTest, OneClusterPerCylinderWithIdsOrderedByPosition) {
  std::vector<Cylinder> stems;
  const PointCloud map = FiveStemPlot(&stems);
  const StemClusterResult r = ClusterStems(map, config::ClusterOptions());
  ASSERT_EQ(r.stems.size(), stems.size());
  EXPECT_EQ(r.stats.stems, stems.size());
  EXPECT_EQ(r.stats.splits, 0u);
  std::vector<int> seen;
  for (size_t k = 0; k < r.stems.size(); ++k) {
    const StemCluster& s = r.stems[k];
    EXPECT_EQ(s.tree_id, static_cast<int32_t>(k + 1));
    const auto [truth, share] = Majority(map, s);
    ASSERT_GE(truth, 0);
    seen.push_back(truth);
    EXPECT_GT(share, 0.99) << "tree " << s.tree_id;
    const Cylinder& c = stems[static_cast<size_t>(truth)];
    // The base is the axis at the ground (120 m), found through the lean.
    EXPECT_LT((s.base_xyz_m - (c.base_m + Eigen::Vector3d(0, 0, 120))).norm(), 0.03) << "tree " << s.tree_id;
    EXPECT_GT(s.axis_direction.dot(c.axis), std::cos(2 * cluster_testing::kPi / 180)) << "tree " << s.tree_id;
    EXPECT_EQ(s.num_points, s.point_indices.size());
    EXPECT_NEAR(s.min_height_m, 0.5, 0.03);
    EXPECT_NEAR(s.max_height_m, 3.0, 0.03);
    if (k > 0) {
      EXPECT_LT(r.stems[k - 1].base_xyz_m.x(), s.base_xyz_m.x());
    }
    for (uint32_t i : s.point_indices) EXPECT_EQ(r.point_tree_id[i], s.tree_id);
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4}));
  // Ground and foliage never get a tree.
  const auto& label = map.Field("label");
  for (size_t i = 0; i < map.size(); ++i) {
    if (label[i] != static_cast<double>(SemanticClass::kTrunk)) {
      ASSERT_EQ(r.point_tree_id[i], -1);
    }
  }
  EXPECT_GT(r.stats.noise_points, 100u);
}

TEST(StemClustersTest, TwoStems25CmApartAreSplit) {
  std::mt19937_64 rng(2);
  PointCloud map = cluster_testing::EmptyMap();
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.10), 0, &rng);
  cluster_testing::AddCylinder(&map, Stem(0.25, 0.01, 0.11, 3, 0), 1, &rng);
  const StemClusterResult r = ClusterStems(map, config::ClusterOptions());
  EXPECT_EQ(r.stats.clusters_found, 1u);  // their point clouds touch
  EXPECT_EQ(r.stats.splits, 1u);
  ASSERT_EQ(r.stems.size(), 2u);
  for (const auto& s : r.stems) {
    const auto [truth, share] = Majority(map, s);
    EXPECT_EQ(truth, s.tree_id - 1);  // ordered by x
    EXPECT_GT(share, 0.97);
  }
}

TEST(StemClustersTest, OcclusionGapIsMerged) {
  std::mt19937_64 rng(3);
  PointCloud map = cluster_testing::EmptyMap();
  // One stem seen from one side with nothing between 1.0 and 1.6 m (a shrub in front).
  Cylinder low = Stem(2, 3, 0.14, 6, 90), high = low;
  low.height_to_m = 1.0;
  high.height_from_m = 1.6;
  low.arc_start_deg = high.arc_start_deg = 200;
  low.arc_span_deg = high.arc_span_deg = 160;
  cluster_testing::AddCylinder(&map, low, 0, &rng);
  cluster_testing::AddCylinder(&map, high, 0, &rng);
  const StemClusterResult r = ClusterStems(map, config::ClusterOptions());
  EXPECT_EQ(r.stats.clusters_found, 2u);
  EXPECT_EQ(r.stats.merges, 1u);
  ASSERT_EQ(r.stems.size(), 1u);
  size_t in_band = 0;
  for (double h : map.Field("height_m")) in_band += h >= 0.5 && h <= 3.0;
  EXPECT_EQ(r.stems[0].num_points, in_band);
  // Without the merge the upper piece floats above max_base_height_m and is lost.
  config::ClusterOptions no_merge;
  no_merge.merge_max_gap_m = 0.3;
  no_merge.min_height_span_m = 0.3;  // keep the 0.5 m lower piece
  const StemClusterResult lost = ClusterStems(map, no_merge);
  EXPECT_EQ(lost.stats.merges, 0u);
  EXPECT_EQ(lost.stats.discarded_high, 1u);
  ASSERT_EQ(lost.stems.size(), 1u);
  EXPECT_LT(lost.stems[0].num_points, in_band / 2);
}

TEST(StemClustersTest, FloatingBranchIsDiscarded) {
  std::mt19937_64 rng(4);
  PointCloud map = cluster_testing::EmptyMap();
  Cylinder stem = Stem(0, 0, 0.15);
  stem.height_to_m = 8;
  cluster_testing::AddCylinder(&map, stem, 0, &rng);
  // A thick branch 4–6 m above ground, leaving the stem at 50° but apart from it.
  Cylinder branch;
  branch.base_m = Eigen::Vector3d(0.6, 0, 0);
  branch.axis = cluster_testing::Leaning(50, 0);
  branch.radius_m = 0.06;
  branch.height_from_m = 4.0;
  branch.height_to_m = 6.0;
  cluster_testing::AddCylinder(&map, branch, 1, &rng);
  // A low piece of another branch inside the default band, 2–2.8 m: floating too.
  Cylinder low_branch = branch;
  low_branch.base_m = Eigen::Vector3d(-2.0, 1.0, 0);
  low_branch.axis = cluster_testing::Leaning(40, 180);
  low_branch.height_from_m = 2.0;
  low_branch.height_to_m = 2.8;
  cluster_testing::AddCylinder(&map, low_branch, 2, &rng);

  config::ClusterOptions tall_band;
  tall_band.band_max_height_m = 7.0;
  const StemClusterResult r = ClusterStems(map, tall_band);
  EXPECT_EQ(r.stats.discarded_high, 2u);
  ASSERT_EQ(r.stems.size(), 1u);
  EXPECT_EQ(Majority(map, r.stems[0]), std::make_pair(0, 1.0));
  const StemClusterResult d = ClusterStems(map, config::ClusterOptions());
  EXPECT_EQ(d.stats.discarded_high, 1u);
  ASSERT_EQ(d.stems.size(), 1u);
  // The branches' points carry no tree.
  const auto& truth = map.Field("truth");
  for (size_t i = 0; i < map.size(); ++i) {
    if (truth[i] != 0) {
      ASSERT_EQ(r.point_tree_id[i], -1);
    }
  }
}

TEST(StemClustersTest, SmallClustersAreDiscarded) {
  std::mt19937_64 rng(5);
  PointCloud map = cluster_testing::EmptyMap();
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.15), 0, &rng);
  Cylinder sapling = Stem(3, 0, 0.02);
  sapling.density_per_m2 = 1000;  // ~310 points in the band: one cluster, too small
  cluster_testing::AddCylinder(&map, sapling, 1, &rng);
  config::ClusterOptions o;
  o.min_cluster_points = 400;
  const StemClusterResult r = ClusterStems(map, o);
  EXPECT_EQ(r.stats.clusters_found, 2u);
  EXPECT_EQ(r.stats.discarded_small, 1u);
  ASSERT_EQ(r.stems.size(), 1u);
}

TEST(StemClustersTest, ShortBlobsAreDiscarded) {
  std::mt19937_64 rng(7);
  PointCloud map = cluster_testing::EmptyMap();
  cluster_testing::AddCylinder(&map, Stem(0, 0, 0.15), 0, &rng);
  // A shrub that segmentation called trunk: a dense ball 0.3 m across at 0.8 m.
  std::normal_distribution<double> ball(0.0, 0.08);
  for (int i = 0; i < 600; ++i) {
    // One draw per statement, z's first (as g++ evaluated the arguments).
    const double z = ball(rng), y = ball(rng), x = ball(rng);
    cluster_testing::AddPoint(&map, Eigen::Vector3d(2 + x, 1 + y, 0.8 + z), SemanticClass::kTrunk, 0.0, 1);
  }
  const StemClusterResult r = ClusterStems(map, config::ClusterOptions());
  EXPECT_EQ(r.stats.clusters_found, 2u);
  EXPECT_EQ(r.stats.discarded_short, 1u);
  ASSERT_EQ(r.stems.size(), 1u);
  EXPECT_EQ(Majority(map, r.stems[0]).first, 0);
}

TEST(StemClustersTest, IdenticalForAnyThreadCount) {
  std::vector<Cylinder> stems;
  PointCloud map = FiveStemPlot(&stems);
  std::mt19937_64 rng(6);
  cluster_testing::AddCylinder(&map, Stem(5.0, 2.0, 0.10), 5, &rng);
  cluster_testing::AddCylinder(&map, Stem(5.24, 2.0, 0.10), 6, &rng);
  StemClusterResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = ClusterStems(map, config::ClusterOptions());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = ClusterStems(map, config::ClusterOptions());
  }
  EXPECT_EQ(one.point_tree_id, two.point_tree_id);
  ASSERT_EQ(one.stems.size(), two.stems.size());
  EXPECT_EQ(one.stems.size(), 7u);
  for (size_t k = 0; k < one.stems.size(); ++k) {
    EXPECT_EQ(one.stems[k].point_indices, two.stems[k].point_indices);
    EXPECT_EQ(one.stems[k].base_xyz_m, two.stems[k].base_xyz_m);
    EXPECT_EQ(one.stems[k].axis_direction, two.stems[k].axis_direction);
  }
}

TEST(StemClustersTest, ErrorsNameTheKeyOrTheField) {
  PointCloud map = cluster_testing::EmptyMap();
  config::ClusterOptions bad;
  bad.eps_m = 0;
  try {
    ClusterStems(map, bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cluster.eps_m: must be > 0");
  }
  map.RemoveField("height_m");
  try {
    ClusterStems(map, config::ClusterOptions());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("height_m"));
  }
  PointCloud empty = cluster_testing::EmptyMap();
  const StemClusterResult r = ClusterStems(empty, config::ClusterOptions());
  EXPECT_TRUE(r.stems.empty());
  EXPECT_TRUE(r.point_tree_id.empty());
}

}  // namespace
}  // namespace forestinv::trees
