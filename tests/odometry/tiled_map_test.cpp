// The tiled registration map against one ikd-tree holding the same points:
// the same downsampled content, the same k-nearest answers (queries on tile
// edges and corners, far outside the map, with and without a reach), the same
// after box deletes; and the same content on one thread as on two.
#include "forestinv/odometry/tiled_map.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <limits>
#include <tuple>

#include "forestinv/core/error.hpp"
#include "forestinv/odometry/cube_budget.hpp"
#include "odometry/random_points.hpp"

namespace forestinv::odometry {
namespace {

constexpr double kVoxel = 0.25;
constexpr double kTile = 4.0;  // 16 voxels

std::vector<Eigen::Vector3f> RandomPoints(size_t n, float extent_m, uint32_t seed) {
  return testing::RandomSlab(n, extent_m, 0.2f, seed);
}

std::vector<std::tuple<float, float, float, uint32_t>> Sorted(const std::vector<IkdNeighbour>& points) {
  std::vector<std::tuple<float, float, float, uint32_t>> out;
  for (const auto& p : points) out.emplace_back(p.point.x(), p.point.y(), p.point.z(), p.tag);
  std::sort(out.begin(), out.end());
  return out;
}

// Queries that stress the tiles: on their edges and corners, just inside and
// outside them, and far from every point.
std::vector<Eigen::Vector3f> Queries(uint32_t seed) {
  std::vector<Eigen::Vector3f> q = RandomPoints(150, 14.0f, seed);
  for (float x = -12; x <= 12; x += 4) {
    for (float y = -12; y <= 12; y += 4) {
      q.emplace_back(x, y, 0.0f);
      q.emplace_back(x + 0.01f, y - 0.01f, 0.5f);
      q.emplace_back(x - 0.3f, y + 1.7f, -0.4f);
    }
  }
  q.emplace_back(100.0f, -80.0f, 3.0f);
  q.emplace_back(-40.0f, 0.0f, 0.0f);
  return q;
}

void ExpectSameAnswers(const TiledMap& tiled, const IkdTree& tree, uint32_t seed) {
  ASSERT_EQ(tiled.size(), tree.size());
  EXPECT_EQ(Sorted(tiled.Points()), Sorted(tree.Points()));
  std::vector<IkdNeighbour> a, b;
  const std::vector<Eigen::Vector3f> queries = Queries(seed);
  for (int k : {1, 5}) {
    for (float reach : {0.4f, 2.5f, std::numeric_limits<float>::infinity()}) {
      std::vector<std::vector<IkdNeighbour>> batch;
      tiled.KNearestBatch(queries, k, &batch, reach);
      ASSERT_EQ(batch.size(), queries.size());
      for (size_t j = 0; j < queries.size(); ++j) {
        const Eigen::Vector3f& q = queries[j];
        tiled.KNearest(q, k, &a, reach);
        tree.KNearest(q, k, &b, reach);
        ASSERT_EQ(a.size(), b.size()) << "query " << q.transpose() << " k " << k << " reach " << reach;
        ASSERT_EQ(batch[j].size(), b.size()) << "query " << q.transpose() << " k " << k << " reach " << reach;
        for (size_t i = 0; i < a.size(); ++i) {
          EXPECT_EQ(a[i].squared_distance_m2, b[i].squared_distance_m2) << "query " << q.transpose();
          EXPECT_EQ(batch[j][i].squared_distance_m2, b[i].squared_distance_m2) << "query " << q.transpose();
        }
      }
    }
  }
}

TEST(TiledMap, AnswersAsOneTreeThroughInsertsAndDeletes) {
  TiledMap tiled(kTile);
  IkdTree tree;
  uint32_t scan = 0;
  for (uint32_t seed : {1u, 2u, 3u}) {
    const auto points = RandomPoints(4000, 12.0f, seed);
    const std::vector<uint32_t> tags(points.size(), scan++);
    const size_t a = tiled.InsertDownsampled(points, tags, kVoxel);
    const size_t b = tree.InsertDownsampled(points, tags, kVoxel);
    EXPECT_EQ(a, b);
    ExpectSameAnswers(tiled, tree, seed + 10);
  }
  EXPECT_GT(tiled.num_tiles(), 30u);  // 24 m square in 4 m tiles: 36
  // A box across tiles, then one that empties whole tiles (they are dropped).
  const IkdBox cross{Eigen::Vector3f(-5, -3, -1), Eigen::Vector3f(6.5f, 2, 0.5f)};
  EXPECT_EQ(tiled.DeleteBox(cross), tree.DeleteBox(cross));
  ExpectSameAnswers(tiled, tree, 20);
  const size_t tiles = tiled.num_tiles();
  const IkdBox west{Eigen::Vector3f(-100, -100, -100), Eigen::Vector3f(-4, 100, 100)};
  EXPECT_EQ(tiled.DeleteBox(west), tree.DeleteBox(west));
  EXPECT_LE(tiled.num_tiles(), tiles - 12);  // the two western columns of six
  ExpectSameAnswers(tiled, tree, 21);
}

TEST(TiledMap, FindsTheNearestPointManyTilesAway) {
  TiledMap tiled(kTile);
  tiled.InsertDownsampled({Eigen::Vector3f(30.5f, -21.0f, 1.0f), Eigen::Vector3f(-2.0f, 1.0f, 0.0f)}, {7, 8},
                          kVoxel);
  std::vector<IkdNeighbour> found;
  tiled.KNearest(Eigen::Vector3f(26.0f, -18.0f, 0.0f), 1, &found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].tag, 7u);
  tiled.KNearest(Eigen::Vector3f(26.0f, -18.0f, 0.0f), 2, &found);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[1].tag, 8u);
  tiled.KNearest(Eigen::Vector3f(26.0f, -18.0f, 0.0f), 2, &found, 5.0f);
  EXPECT_EQ(found.size(), 0u);  // 5.5 m away: beyond the reach
}

// The odometry's growth budget (a cap per 2 m cube, which tiles of 4 m do not
// split) refuses the same points on the tiles, filled one by one, as on one tree.
TEST(TiledMap, WithABudgetKeepsWhatOneTreeKeeps) {
  TiledMap tiled(kTile);
  IkdTree tree;
  CubeBudget tiled_budget(2.0, 25), tree_budget(2.0, 25);
  for (uint32_t seed : {7u, 8u, 9u}) {
    const auto points = RandomPoints(5000, 12.0f, seed);
    const std::vector<uint32_t> tags(points.size(), seed);
    tiled.InsertDownsampled(points, tags, kVoxel, [&](const Eigen::Vector3f& p) { return tiled_budget.Admit(p); });
    tree.InsertDownsampled(points, tags, kVoxel, [&](const Eigen::Vector3f& p) { return tree_budget.Admit(p); });
  }
  EXPECT_GT(tree_budget.refused(), 0u);
  EXPECT_EQ(tiled_budget.refused(), tree_budget.refused());
  ExpectSameAnswers(tiled, tree, 30);
}

TEST(TiledMap, SameContentOnAnyThreadCount) {
  std::vector<std::vector<IkdNeighbour>> results;
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    TiledMap tiled(kTile);
    for (uint32_t seed : {5u, 6u}) {
      const auto points = RandomPoints(6000, 12.0f, seed);
      tiled.InsertDownsampled(points, std::vector<uint32_t>(points.size(), seed), kVoxel);
    }
    results.push_back(tiled.Points());
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  for (size_t i = 0; i < results[0].size(); ++i) {
    EXPECT_EQ(results[0][i].point, results[1][i].point);
    EXPECT_EQ(results[0][i].tag, results[1][i].tag);
  }
}

TEST(TiledMap, RejectsBadInput) {
  EXPECT_THROW(TiledMap(0.0), Error);
  EXPECT_THROW(TiledMap(-1.0), Error);
  TiledMap tiled(kTile);
  EXPECT_THROW(tiled.InsertDownsampled({Eigen::Vector3f(1, 2, 3)}, {}, kVoxel), Error);
  EXPECT_THROW(tiled.InsertDownsampled({Eigen::Vector3f(1, NAN, 3)}, {0}, kVoxel), Error);
  EXPECT_EQ(tiled.size(), 0u);
}

}  // namespace
}  // namespace forestinv::odometry
