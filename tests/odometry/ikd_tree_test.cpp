// The incremental k-d tree against brute force: k-nearest, radius and box
// searches after builds, inserts and box deletes; on-tree downsampling keeps
// one point per voxel, the most central; rebuilds keep the tree shallow.
#include "forestinv/odometry/ikd_tree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "forestinv/odometry/cube_budget.hpp"
#include "odometry/random_points.hpp"

namespace forestinv::odometry {
namespace {

struct Reference {
  std::vector<Eigen::Vector3f> points;
  std::vector<uint32_t> tags;
  std::vector<bool> alive;
};

std::vector<Eigen::Vector3f> RandomPoints(size_t n, float extent_m, uint32_t seed) {
  return testing::RandomSlab(n, extent_m, 0.3f, seed);
}

// Squared distances of the k nearest living points, ascending.
std::vector<float> BruteKnn(const Reference& ref, const Eigen::Vector3f& q, size_t k) {
  std::vector<float> d;
  for (size_t i = 0; i < ref.points.size(); ++i) {
    if (ref.alive[i]) d.push_back((ref.points[i] - q).squaredNorm());
  }
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

std::set<uint32_t> BruteRadius(const Reference& ref, const Eigen::Vector3f& q, float r) {
  std::set<uint32_t> out;
  for (size_t i = 0; i < ref.points.size(); ++i) {
    if (ref.alive[i] && (ref.points[i] - q).squaredNorm() <= r * r) out.insert(ref.tags[i]);
  }
  return out;
}

void ExpectMatchesBruteForce(const IkdTree& tree, const Reference& ref, uint32_t seed) {
  size_t alive = 0;
  for (bool a : ref.alive) alive += a ? 1 : 0;
  ASSERT_EQ(tree.size(), alive);
  const auto queries = RandomPoints(200, 12.0f, seed);
  std::vector<IkdNeighbour> found;
  // The interleaved searches answer as the one-at-a-time ones, neighbour for neighbour.
  for (int k : {1, 5, 12}) {
    for (float reach : {0.5f, std::numeric_limits<float>::infinity()}) {
      std::vector<std::vector<IkdNeighbour>> batch;
      tree.KNearestBatch(queries, k, &batch, reach);
      ASSERT_EQ(batch.size(), queries.size());
      for (size_t i = 0; i < queries.size(); ++i) {
        tree.KNearest(queries[i], k, &found, reach);
        ASSERT_EQ(batch[i].size(), found.size());
        for (size_t j = 0; j < found.size(); ++j) {
          EXPECT_EQ(batch[i][j].tag, found[j].tag);
          EXPECT_EQ(batch[i][j].squared_distance_m2, found[j].squared_distance_m2);
        }
      }
    }
  }
  for (const auto& q : queries) {
    for (int k : {1, 5, 12}) {
      tree.KNearest(q, k, &found);
      const auto truth = BruteKnn(ref, q, static_cast<size_t>(k));
      ASSERT_EQ(found.size(), truth.size());
      for (size_t i = 0; i < truth.size(); ++i) {
        EXPECT_FLOAT_EQ(found[i].squared_distance_m2, truth[i]);
        EXPECT_FLOAT_EQ((found[i].point - q).squaredNorm(), found[i].squared_distance_m2);
      }
    }
    tree.RadiusSearch(q, 1.5f, &found);
    std::set<uint32_t> tags;
    for (const auto& n : found) tags.insert(n.tag);
    EXPECT_EQ(tags.size(), found.size());
    EXPECT_EQ(tags, BruteRadius(ref, q, 1.5f));
  }
}

TEST(IkdTree, BuildMatchesBruteForce) {
  Reference ref;
  ref.points = RandomPoints(3000, 10.0f, 1);
  for (uint32_t i = 0; i < ref.points.size(); ++i) ref.tags.push_back(i);
  ref.alive.assign(ref.points.size(), true);
  IkdTree tree;
  tree.Build(ref.points);
  ExpectMatchesBruteForce(tree, ref, 2);
  // A balanced build: the splits halve the points until a bucket holds the
  // rest, so ⌈log2((n + 1) / (b + 1))⌉ nodes and a bucket (3000 points: 10).
  const double per_bucket = IkdTree::kBucketPoints + 1.0;
  EXPECT_EQ(tree.Height(), 1 + static_cast<int>(std::ceil(std::log2((ref.points.size() + 1.0) / per_bucket))));
}

// A bucket fills up to kBucketPoints, takes a new point in place of deleted
// ones, and splits in two when full: the height tells which happened.
TEST(IkdTree, BucketsFillReuseDeletedPlacesAndSplit) {
  const size_t full = IkdTree::kBucketPoints;
  Reference ref;
  ref.points = RandomPoints(full, 2.0f, 5);
  for (uint32_t i = 0; i < ref.points.size(); ++i) ref.tags.push_back(i);
  ref.alive.assign(ref.points.size(), true);
  IkdTree tree;
  tree.Build(ref.points);
  EXPECT_EQ(tree.Height(), 1);  // one bucket
  // Delete the points with x < 0 (about half), then insert as many: they take the freed places.
  const IkdBox west{Eigen::Vector3f(-10, -10, -10), Eigen::Vector3f(0, 10, 10)};
  const size_t deleted = tree.DeleteBox(west);
  ASSERT_GT(deleted, 0u);
  ASSERT_LT(deleted, full);
  for (size_t i = 0; i < ref.points.size(); ++i) ref.alive[i] = !west.Contains(ref.points[i]);
  const auto more = RandomPoints(deleted, 2.0f, 6);
  for (size_t i = 0; i < more.size(); ++i) {
    tree.Insert(more[i], 100 + static_cast<uint32_t>(i));
    ref.points.push_back(more[i]);
    ref.tags.push_back(100 + static_cast<uint32_t>(i));
    ref.alive.push_back(true);
  }
  EXPECT_EQ(tree.size(), full);
  EXPECT_EQ(tree.Height(), 1);
  ExpectMatchesBruteForce(tree, ref, 7);
  // One more: the full bucket splits into a node over two buckets.
  tree.Insert(Eigen::Vector3f(0.1f, 0.2f, 0.3f), 999);
  ref.points.emplace_back(0.1f, 0.2f, 0.3f);
  ref.tags.push_back(999);
  ref.alive.push_back(true);
  EXPECT_EQ(tree.Height(), 2);
  ExpectMatchesBruteForce(tree, ref, 8);
}

TEST(IkdTree, KNearestRespectsMaxDistance) {
  IkdTree tree;
  tree.Build({Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(3, 0, 0)});
  std::vector<IkdNeighbour> found;
  tree.KNearest(Eigen::Vector3f(0.1f, 0, 0), 3, &found, 1.0f);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].tag, 0u);
  EXPECT_EQ(found[1].tag, 1u);
}

// Inserts in sorted order (the worst case for a plain k-d tree), box deletes
// of slabs, more inserts: the answers stay exact and the tree stays shallow.
TEST(IkdTree, InsertsAndBoxDeletesMatchBruteForce) {
  Reference ref;
  IkdTree tree;
  auto points = RandomPoints(6000, 10.0f, 3);
  std::sort(points.begin(), points.end(),
            [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.x() < b.x(); });
  for (size_t i = 0; i < points.size(); ++i) {
    tree.Insert(points[i], static_cast<uint32_t>(i));
    ref.points.push_back(points[i]);
    ref.tags.push_back(static_cast<uint32_t>(i));
    ref.alive.push_back(true);
  }
  ExpectMatchesBruteForce(tree, ref, 4);
  EXPECT_GT(tree.stats().rebuilds, 0u);
  EXPECT_LE(tree.Height(), 2 * static_cast<int>(std::ceil(std::log2(points.size() + 1.0))));

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  for (int d = 0; d < 20; ++d) {
    IkdBox box;
    const Eigen::Vector3f c(u(rng), u(rng), 0.3f * u(rng));
    const Eigen::Vector3f half(d % 4 == 0 ? 6.0f : 1.5f, 2.0f, 1.0f);
    box.min = c - half;
    box.max = c + half;
    size_t expected = 0;
    for (size_t i = 0; i < ref.points.size(); ++i) {
      if (ref.alive[i] && box.Contains(ref.points[i])) {
        ref.alive[i] = false;
        ++expected;
      }
    }
    EXPECT_EQ(tree.DeleteBox(box), expected);
  }
  ExpectMatchesBruteForce(tree, ref, 6);
  // Deleted nodes are rebuilt away, not kept for ever.
  EXPECT_LE(tree.points_held(), 2 * tree.size() + 16);

  const auto more = RandomPoints(2000, 10.0f, 7);
  for (size_t i = 0; i < more.size(); ++i) {
    const uint32_t tag = static_cast<uint32_t>(ref.points.size());
    tree.Insert(more[i], tag);
    ref.points.push_back(more[i]);
    ref.tags.push_back(tag);
    ref.alive.push_back(true);
  }
  ExpectMatchesBruteForce(tree, ref, 8);
  std::vector<IkdNeighbour> in_box;
  IkdBox box{Eigen::Vector3f(-2, -2, -1), Eigen::Vector3f(3, 1, 1)};
  tree.BoxSearch(box, &in_box);
  size_t expected = 0;
  for (size_t i = 0; i < ref.points.size(); ++i) expected += ref.alive[i] && box.Contains(ref.points[i]) ? 1 : 0;
  EXPECT_EQ(in_box.size(), expected);
  for (const auto& n : in_box) EXPECT_TRUE(box.Contains(n.point));
}

TEST(IkdTree, DeletingEverythingEmptiesTheTree) {
  IkdTree tree;
  tree.Build(RandomPoints(500, 5.0f, 9));
  EXPECT_EQ(tree.DeleteBox({Eigen::Vector3f::Constant(-100), Eigen::Vector3f::Constant(100)}), 500u);
  EXPECT_EQ(tree.size(), 0u);
  EXPECT_EQ(tree.points_held(), 0u);
  std::vector<IkdNeighbour> found;
  tree.KNearest(Eigen::Vector3f::Zero(), 5, &found);
  EXPECT_TRUE(found.empty());
  tree.Insert(Eigen::Vector3f(1, 2, 3), 7);
  tree.KNearest(Eigen::Vector3f::Zero(), 5, &found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].tag, 7u);
}

// Each voxel ends with exactly one point: the most central of the points offered to it.
TEST(IkdTree, InsertDownsampledKeepsTheMostCentralPointPerVoxel) {
  const double voxel = 0.5;
  IkdTree tree;
  std::map<std::tuple<int, int, int>, std::pair<float, uint32_t>> best;  // voxel → (distance², tag)
  for (uint32_t batch = 0; batch < 4; ++batch) {
    const auto points = RandomPoints(3000, 4.0f, 20 + batch);
    std::vector<uint32_t> tags(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      tags[i] = batch * 10000 + static_cast<uint32_t>(i);
      const Eigen::Vector3f v = (points[i] / voxel).array().floor();
      const auto key = std::make_tuple(int(v.x()), int(v.y()), int(v.z()));
      const Eigen::Vector3f centre = (v.array() + 0.5f).matrix() * float(voxel);
      const float d2 = (points[i] - centre).squaredNorm();
      auto it = best.find(key);
      if (it == best.end() || d2 < it->second.first) best[key] = {d2, tags[i]};
    }
    tree.InsertDownsampled(points, tags, voxel);
  }
  const auto kept = tree.Points();
  ASSERT_EQ(kept.size(), best.size());
  std::set<uint32_t> kept_tags;
  for (const auto& n : kept) kept_tags.insert(n.tag);
  for (const auto& [key, value] : best) EXPECT_EQ(kept_tags.count(value.second), 1u);
}

// With a budget of 30 voxels per 2 m cube, a cube stops filling at 30 while
// the cubes below budget keep every voxel, and a full cube's voxels are still
// replaced by more central points (a budget on growth, not on refinement).
TEST(IkdTree, InsertDownsampledWithABudgetStopsFillingFullCubes) {
  const double voxel = 0.25;
  IkdTree capped, free;
  CubeBudget budget(2.0, 30);
  auto coarse = [](const Eigen::Vector3f& p) {
    const Eigen::Vector3f v = (p / 2.0f).array().floor();
    return std::make_tuple(int(v.x()), int(v.y()), int(v.z()));
  };
  for (uint32_t batch = 0; batch < 4; ++batch) {
    const auto points = RandomPoints(3000, 4.0f, 40 + batch);
    const std::vector<uint32_t> tags(points.size(), batch);
    capped.InsertDownsampled(points, tags, voxel, [&](const Eigen::Vector3f& p) { return budget.Admit(p); });
    free.InsertDownsampled(points, tags, voxel);
  }
  std::map<std::tuple<int, int, int>, int> in_capped, in_free;
  for (const auto& n : capped.Points()) ++in_capped[coarse(n.point)];
  for (const auto& n : free.Points()) ++in_free[coarse(n.point)];
  int full = 0;
  for (const auto& [cube, n] : in_free) {
    EXPECT_EQ(in_capped[cube], std::min(n, 30));
    full += n > 30;
  }
  EXPECT_GT(full, 10);
  EXPECT_GT(budget.refused(), 0u);
  EXPECT_EQ(budget.cubes(), in_free.size());
  // Later batches still replaced points in full cubes.
  bool replaced = false;
  for (const auto& n : capped.Points()) replaced = replaced || n.tag > 0;
  EXPECT_TRUE(replaced);
}

TEST(CubeBudget, ForgetsOnlyCubesOutsideTheSquare) {
  CubeBudget budget(1.0, 1);
  EXPECT_TRUE(budget.Admit({0.5f, 0.5f, 0}));
  EXPECT_FALSE(budget.Admit({0.6f, 0.4f, 0.2f}));  // same cube, full
  EXPECT_TRUE(budget.Admit({10.5f, 0.5f, 0}));
  EXPECT_TRUE(budget.Admit({-3.5f, 0.5f, 0}));
  budget.ForgetOutsideSquare({0, 0, 0}, 5.0f);  // the cube at x 10 is outside
  EXPECT_EQ(budget.cubes(), 2u);
  EXPECT_TRUE(budget.Admit({10.2f, 0.7f, 0}));
  EXPECT_FALSE(budget.Admit({-3.2f, 0.1f, 0.5f}));
  CubeBudget none(1.0, 0);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(none.Admit({0, 0, 0}));
  EXPECT_FALSE(none.enabled());
}

// The downsampled insertion's cube index against a brute-force model through
// every kind of change: a Build and Inserts that put several points in a cube
// (the index's crowded path), downsampled batches, and box deletes (which
// drop the index while a cube is crowded and filter it otherwise).
TEST(IkdTree, DownsampledInsertionAgreesWithBruteForceThroughMixedChanges) {
  const float voxel = 0.25f;
  struct Entry {
    Eigen::Vector3f point;
    uint32_t tag;
  };
  std::vector<Entry> model;
  const auto cube_of = [&](const Eigen::Vector3f& p) { return Eigen::Vector3f((p / voxel).array().floor()); };
  const auto model_downsampled = [&](const std::vector<Eigen::Vector3f>& points, uint32_t first_tag) {
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3f cube = cube_of(points[i]);
      const Eigen::Vector3f centre = cube * voxel + Eigen::Vector3f::Constant(0.5f * voxel);
      const float d_new = (points[i] - centre).squaredNorm();
      bool keep = true;
      for (const Entry& e : model) {
        if (cube_of(e.point) == cube && (e.point - centre).squaredNorm() <= d_new) keep = false;
      }
      if (!keep) continue;
      model.erase(std::remove_if(model.begin(), model.end(), [&](const Entry& e) { return cube_of(e.point) == cube; }),
                  model.end());
      model.push_back({points[i], first_tag + static_cast<uint32_t>(i)});
    }
  };
  const auto tags_from = [](size_t n, uint32_t first) {
    std::vector<uint32_t> t(n);
    for (size_t i = 0; i < n; ++i) t[i] = first + static_cast<uint32_t>(i);
    return t;
  };
  const auto expect_same = [&](const IkdTree& tree, const char* after) {
    std::multiset<uint32_t> got, want;
    for (const auto& n : tree.Points()) got.insert(n.tag);
    for (const Entry& e : model) want.insert(e.tag);
    EXPECT_EQ(got, want) << "after " << after;
  };

  IkdTree tree;
  // One downsampled batch of random points into both.
  const auto batch = [&](uint32_t seed, uint32_t first_tag) {
    const auto points = RandomPoints(1500, 3.0f, seed);
    tree.InsertDownsampled(points, tags_from(points.size(), first_tag), voxel);
    model_downsampled(points, first_tag);
  };
  const auto delete_box = [&](const IkdBox& box) {
    tree.DeleteBox(box);
    model.erase(std::remove_if(model.begin(), model.end(), [&](const Entry& e) { return box.Contains(e.point); }),
                model.end());
  };
  const auto built = RandomPoints(1500, 2.0f, 71);  // ~6 points per cube: crowded
  tree.Build(built, tags_from(built.size(), 0));
  for (size_t i = 0; i < built.size(); ++i) model.push_back({built[i], static_cast<uint32_t>(i)});
  batch(72, 10000);
  expect_same(tree, "a downsampled batch over a built tree");

  delete_box({Eigen::Vector3f(-1, -3, -3), Eigen::Vector3f(0.5f, 3, 3)});
  batch(73, 20000);
  expect_same(tree, "a box delete and a second batch");

  const auto extra = RandomPoints(300, 3.0f, 74);
  for (size_t i = 0; i < extra.size(); ++i) {
    tree.Insert(extra[i], 30000 + static_cast<uint32_t>(i));
    model.push_back({extra[i], 30000 + static_cast<uint32_t>(i)});
  }
  batch(75, 40000);
  expect_same(tree, "plain inserts and a third batch");

  // A tree filled by downsampled batches only has no crowded cube: a box
  // delete filters the index instead of dropping it.
  tree = IkdTree();
  model.clear();
  batch(75, 40000);
  delete_box({Eigen::Vector3f(1, 1, -3), Eigen::Vector3f(3, 3, 3)});
  batch(76, 50000);
  expect_same(tree, "a second box delete and a fourth batch");
}

// Points on a lattice share coordinates, so the points a downsampled insert
// replaces often lie exactly on a split plane, where a build may have put them
// on either side: the replaced points are found and deleted all the same, and
// the tree's searches still agree with brute force.
TEST(IkdTree, ReplacingPointsOnSplitPlanesDeletesThem) {
  const float voxel = 0.5f;
  std::vector<Eigen::Vector3f> lattice;
  for (int x = 0; x < 12; ++x) {
    for (int y = 0; y < 12; ++y) {
      for (int z = 0; z < 4; ++z) lattice.emplace_back(0.5f * x + 0.05f, 0.5f * y + 0.05f, 0.5f * z + 0.05f);
    }
  }
  IkdTree tree;
  std::vector<uint32_t> tags(lattice.size());
  for (size_t i = 0; i < tags.size(); ++i) tags[i] = static_cast<uint32_t>(i);
  tree.InsertDownsampled(lattice, tags, voxel);  // one per cube, each 0.2 m off-centre
  ASSERT_EQ(tree.size(), lattice.size());
  // Every other cube gets a point nearer its centre: its lattice point goes.
  std::vector<Eigen::Vector3f> better;
  std::vector<uint32_t> better_tags;
  Reference ref;
  for (size_t i = 0; i < lattice.size(); ++i) {
    const bool replaced = i % 2 == 0;
    const Eigen::Vector3f p = replaced ? Eigen::Vector3f(lattice[i] + Eigen::Vector3f::Constant(0.19f)) : lattice[i];
    if (replaced) {
      better.push_back(p);
      better_tags.push_back(1000 + static_cast<uint32_t>(i));
    }
    ref.points.push_back(p);
    ref.tags.push_back(replaced ? 1000 + static_cast<uint32_t>(i) : static_cast<uint32_t>(i));
    ref.alive.push_back(true);
  }
  EXPECT_EQ(tree.InsertDownsampled(better, better_tags, voxel), better.size());
  EXPECT_EQ(tree.size(), lattice.size());
  std::multiset<uint32_t> got, want(ref.tags.begin(), ref.tags.end());
  for (const auto& n : tree.Points()) got.insert(n.tag);
  EXPECT_EQ(got, want);
  std::vector<IkdNeighbour> found;
  for (const auto& q : RandomPoints(200, 6.0f, 81)) {
    const Eigen::Vector3f query = q + Eigen::Vector3f(3, 3, 1);
    tree.KNearest(query, 5, &found);
    const std::vector<float> expected = BruteKnn(ref, query, 5);
    ASSERT_EQ(found.size(), expected.size());
    for (size_t j = 0; j < found.size(); ++j) EXPECT_FLOAT_EQ(found[j].squared_distance_m2, expected[j]);
  }
}

// A cube's point replaced by one nearer the centre mostly takes the old
// point's node (its split kept apart from the point); the rest are deleted
// and inserted. Either way the searches agree with brute force, and the
// in-place ones leave no deleted node behind.
TEST(IkdTree, ReplacementsInPlaceKeepTheSearchesRight) {
  const float voxel = 0.5f;
  const auto first = RandomPoints(3000, 6.0f, 91);
  std::vector<uint32_t> tags(first.size());
  for (size_t i = 0; i < tags.size(); ++i) tags[i] = static_cast<uint32_t>(i);
  IkdTree tree;
  tree.InsertDownsampled(first, tags, voxel);
  const size_t kept = tree.size();
  // Each kept point moves halfway to its cube's centre, three times over.
  std::vector<IkdNeighbour> points = tree.Points();
  uint32_t next_tag = 100000;
  for (int round = 0; round < 3; ++round) {
    std::vector<Eigen::Vector3f> nearer;
    std::vector<uint32_t> nearer_tags;
    for (const IkdNeighbour& n : points) {
      const Eigen::Vector3f centre =
          ((n.point / voxel).array().floor() + 0.5f).matrix() * voxel;
      nearer.push_back(0.5f * (n.point + centre));
      nearer_tags.push_back(next_tag++);
    }
    const uint64_t before = tree.stats().replaced_in_place;
    const size_t held_before = tree.points_held();
    EXPECT_EQ(tree.InsertDownsampled(nearer, nearer_tags, voxel), nearer.size());
    const uint64_t in_place = tree.stats().replaced_in_place - before;
    EXPECT_GT(in_place, nearer.size() / 2) << "round " << round;
    // Only the others add a node (until a rebuild drops the deleted ones).
    EXPECT_LE(tree.points_held(), held_before + (nearer.size() - in_place)) << "round " << round;
    ASSERT_EQ(tree.size(), kept);
    Reference ref;
    for (size_t i = 0; i < nearer.size(); ++i) {
      ref.points.push_back(nearer[i]);
      ref.tags.push_back(nearer_tags[i]);
      ref.alive.push_back(true);
    }
    ExpectMatchesBruteForce(tree, ref, 92 + static_cast<uint32_t>(round));
    points = tree.Points();
  }
}

// Compacting (renumbering the nodes depth-first as the tree grows, for
// memory locality) changes where nodes live, never what the tree holds or answers.
TEST(IkdTree, CompactionKeepsContentAndAnswers) {
  IkdTreeOptions compacting;
  compacting.min_compact_size = 500;
  IkdTreeOptions never = compacting;
  never.compact_growth = 0;
  IkdTree a(compacting), b(never);
  for (uint32_t batch = 0; batch < 8; ++batch) {
    const auto points = RandomPoints(2000, 6.0f, 40 + batch);
    std::vector<uint32_t> tags(points.size());
    for (size_t i = 0; i < tags.size(); ++i) tags[i] = batch * 10000 + static_cast<uint32_t>(i);
    a.InsertDownsampled(points, tags, 0.3);
    b.InsertDownsampled(points, tags, 0.3);
  }
  EXPECT_GT(a.stats().compactions, 2u);
  EXPECT_EQ(b.stats().compactions, 0u);
  ASSERT_EQ(a.size(), b.size());
  std::set<uint32_t> ta, tb;
  for (const auto& n : a.Points()) ta.insert(n.tag);
  for (const auto& n : b.Points()) tb.insert(n.tag);
  EXPECT_EQ(ta, tb);
  std::vector<IkdNeighbour> na, nb;
  for (const auto& q : RandomPoints(300, 7.0f, 99)) {
    a.KNearest(q, 5, &na, 1.0f);
    b.KNearest(q, 5, &nb, 1.0f);
    ASSERT_EQ(na.size(), nb.size());
    for (size_t j = 0; j < na.size(); ++j) EXPECT_EQ(na[j].squared_distance_m2, nb[j].squared_distance_m2);
  }
  IkdTreeOptions bad;
  bad.compact_growth = -1;
  EXPECT_THROW(IkdTree{bad}, forestinv::Error);
}

// Same calls, same tree: every answer identical.
TEST(IkdTree, Deterministic) {
  IkdTree a, b;
  const auto points = RandomPoints(4000, 8.0f, 30);
  std::vector<uint32_t> tags(points.size());
  for (uint32_t i = 0; i < tags.size(); ++i) tags[i] = i;
  for (IkdTree* t : {&a, &b}) {
    t->InsertDownsampled(points, tags, 0.2);
    t->DeleteBox({Eigen::Vector3f(-2, -8, -8), Eigen::Vector3f(2, 8, 8)});
  }
  const auto pa = a.Points(), pb = b.Points();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i].tag, pb[i].tag);
  EXPECT_EQ(a.Height(), b.Height());
}

}  // namespace
}  // namespace forestinv::odometry
