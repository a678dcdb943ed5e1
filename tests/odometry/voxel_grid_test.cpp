// Voxel grids: centroids per voxel against a brute-force grouping; the output
// map keeps the first point of each voxel with its fields.
#include "forestinv/odometry/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

namespace forestinv::odometry {
namespace {

// Each voxel's (sum, count) of points, in voxel order (x, then y, then z).
std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> BruteForceGroups(
    const std::vector<Eigen::Vector3d>& points, double voxel) {
  std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> groups;
  for (const auto& p : points) {
    auto& g = groups[{int(std::floor(p.x() / voxel)), int(std::floor(p.y() / voxel)), int(std::floor(p.z() / voxel))}];
    if (g.second == 0) g.first.setZero();
    g.first += p;
    ++g.second;
  }
  return groups;
}

TEST(VoxelCentroids, MatchBruteForceGrouping) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> points(5000);
  for (auto& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const double voxel = 0.5;
  auto groups = BruteForceGroups(points, voxel);
  const auto centroids = VoxelCentroids(points, voxel);
  ASSERT_EQ(centroids.size(), groups.size());
  for (const auto& c : centroids) {
    const auto key = std::make_tuple(int(std::floor(c.x() / voxel)), int(std::floor(c.y() / voxel)),
                                     int(std::floor(c.z() / voxel)));
    ASSERT_EQ(groups.count(key), 1u);
    EXPECT_LT((c - groups[key].first / groups[key].second).norm(), 1e-12);
  }
  // Input order does not matter.
  std::vector<Eigen::Vector3d> reversed(points.rbegin(), points.rend());
  const auto again = VoxelCentroids(reversed, voxel);
  ASSERT_EQ(again.size(), centroids.size());
  for (size_t i = 0; i < again.size(); ++i) EXPECT_LT((again[i] - centroids[i]).norm(), 1e-12);
}

// Centroids come in voxel order (x, then y, then z) whatever the points'
// span: one voxel, a flat layer (no z span), metres around the origin, and
// ±100 km (about 19 bits an axis at 0.5 m).
TEST(VoxelCentroids, ComeInVoxelOrderOverAnySpan) {
  std::mt19937 rng(2);
  const double voxel = 0.5;
  for (const double reach : {0.1, 3.0, 1e5}) {
    for (const bool flat : {false, true}) {
      std::uniform_real_distribution<double> u(-reach, reach);
      std::vector<Eigen::Vector3d> points(3000);
      for (auto& p : points) p = Eigen::Vector3d(u(rng), u(rng), flat ? 0.2 : u(rng));
      const auto groups = BruteForceGroups(points, voxel);
      const auto centroids = VoxelCentroids(points, voxel);
      ASSERT_EQ(centroids.size(), groups.size()) << reach << " " << flat;
      size_t i = 0;
      for (const auto& [key, g] : groups) {
        EXPECT_LT((centroids[i++] - g.first / g.second).norm(), 1e-9) << reach << " " << flat;
      }
    }
  }
}

// The output map holds its points in float (voxel_grid.hpp): its points are
// compared as floats. (Not as double(float(p)): GCC 12.2 at -O2 drops that
// round trip for the two components it vectorises.)
Eigen::Vector3f AsStored(const Eigen::Vector3d& p) { return p.cast<float>(); }

TEST(VoxelMap, KeepsTheFirstPointPerVoxelWithItsFields) {
  VoxelMap map(0.1);
  map.Add({Eigen::Vector3d(0.01, 0.01, 0.01), Eigen::Vector3d(0.5, 0, 0)}, {10, 20}, 0);
  map.Add({Eigen::Vector3d(0.05, 0.05, 0.05), Eigen::Vector3d(0.9, 0, 0)}, {30, 40}, 1);
  const PointCloud cloud = map.ToCloud();
  ASSERT_EQ(cloud.size(), 3u);
  cloud.CheckConsistent();
  EXPECT_EQ(AsStored(cloud.xyz[0]), AsStored(Eigen::Vector3d(0.01, 0.01, 0.01)));
  EXPECT_EQ(cloud.Field("intensity")[0], 10);
  EXPECT_EQ(cloud.Field("scan_index")[0], 0);
  EXPECT_EQ(cloud.Field("intensity")[2], 40);
  EXPECT_EQ(cloud.Field("scan_index")[2], 1);
}

}  // namespace
// The table holds key + 1 so that zero marks a free slot: the voxel whose
// key is 0 (the packing's lowest corner) is a voxel like any other.
TEST(VoxelMap, KeepsTheVoxelWhoseKeyIsZero) {
  const double voxel = 0.5;
  const double corner = -static_cast<double>(int64_t{1} << 20) * voxel + 0.1;
  const Eigen::Vector3d p(corner, corner, corner);
  ASSERT_EQ(VoxelKey(p, voxel), 0u);
  VoxelMap map(voxel);
  map.Add({p, Eigen::Vector3d(corner + 0.2, corner, corner), Eigen::Vector3d(1, 2, 3)}, {}, 0);
  map.Add({p}, {}, 1);
  const PointCloud cloud = map.ToCloud();
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(AsStored(cloud.xyz[0]), AsStored(p));  // up to 3 cm off, 524 km from the origin
  EXPECT_EQ(map.hits(0), 3u);  // the three points of the corner voxel
  EXPECT_EQ(cloud.xyz[1], Eigen::Vector3d(1, 2, 3));
}

TEST(VoxelKey, GivesBackItsVoxel) {
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.2, -0.7, 3.9), Eigen::Vector3d(-1234.5, 987.6, -0.01),
                                  Eigen::Vector3d(0, 0, 0)}) {
    const Eigen::Vector3i v = VoxelOfKey(VoxelKey(p, 0.5));
    for (int a = 0; a < 3; ++a) EXPECT_EQ(v[a], static_cast<int>(std::floor(p[a] / 0.5))) << p.transpose();
  }
}

TEST(VoxelMap, MatchesASetOfVoxelKeysWhileItsTableGrows) {
  // 300k random points over ~100k voxels: the table grows several times; the
  // map keeps exactly the first point of every voxel, in arrival order.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  VoxelMap map(0.13);
  std::set<uint64_t> seen;
  std::vector<Eigen::Vector3f> expected;
  for (int scan = 0; scan < 30; ++scan) {
    std::vector<Eigen::Vector3d> points(10000);
    for (auto& p : points) {
      p = Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (seen.insert(VoxelKey(p, 0.13)).second) expected.push_back(AsStored(p));
    }
    map.Add(points, {}, static_cast<uint32_t>(scan));
  }
  ASSERT_GT(expected.size(), 60000u);
  const PointCloud cloud = map.ToCloud();
  ASSERT_EQ(cloud.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(AsStored(cloud.xyz[i]), expected[i]) << i;
}

// With a cube budget, against brute force: a point opens a voxel only while
// its cube holds fewer than the budget; points in voxels already open still
// count as hits (and, with ranges, still replace the voxel's point), while
// the table grows.
TEST(VoxelMap, ABudgetOpensAtMostSoManyVoxelsPerCube) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const double voxel = 0.05, cube = 0.5;
  const uint32_t budget = 40;  // a 0.5 m cube holds 1000 voxels of 5 cm
  VoxelMap map(voxel, cube, budget);
  std::map<uint64_t, uint32_t> opened;  // per cube
  std::map<uint64_t, size_t> index;     // per open voxel: its point's position in the map
  std::vector<uint32_t> hits;
  uint64_t refused = 0;
  for (int scan = 0; scan < 20; ++scan) {
    std::vector<Eigen::Vector3d> points(5000);
    std::vector<float> ranges(points.size(), 1.0f);
    for (auto& p : points) {
      p = Eigen::Vector3d(u(rng), u(rng), u(rng));
      const uint64_t key = VoxelKey(p, voxel);
      if (index.count(key)) {
        ++hits[index[key]];
      } else if (opened[VoxelKey(p, cube)] < budget) {
        ++opened[VoxelKey(p, cube)];
        index[key] = hits.size();
        hits.push_back(1);
      } else {
        ++refused;
      }
    }
    map.Add(points, {}, static_cast<uint32_t>(scan), &ranges);
  }
  ASSERT_EQ(map.size(), hits.size());
  EXPECT_EQ(map.refused(), refused);
  EXPECT_GT(refused, 20000u);  // the budget did bind: 8 x 8 x 8 cubes of 40
  EXPECT_EQ(map.size(), 512u * budget);
  for (size_t k = 0; k < hits.size(); ++k) ASSERT_EQ(map.hits(k), hits[k]) << k;
  // No budget: every voxel opens.
  VoxelMap all(voxel);
  std::vector<Eigen::Vector3d> one = {{0.01, 0.01, 0.01}, {0.07, 0.01, 0.01}};
  all.Add(one, {}, 0);
  EXPECT_EQ(all.size(), 2u);
  EXPECT_EQ(all.refused(), 0u);
}

// With ranges, each voxel keeps the point measured from nearest, with that
// point's fields; against brute force over random points and ranges while the
// table grows (a point's slot must survive every rehash).
TEST(VoxelMap, WithRangesKeepsTheNearestObservationPerVoxel) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::uniform_real_distribution<float> range(0.5f, 40.0f);
  VoxelMap map(0.1);
  struct Best {
    size_t order;  // index of the voxel's first point among all voxels
    Eigen::Vector3f xyz;
    float range, intensity, time;
    uint32_t scan;
    uint16_t ring;
  };
  std::map<uint64_t, Best> best;
  std::uniform_real_distribution<float> sweep(-0.1f, 0.0f);
  std::vector<int64_t> stamps_ns;  // by scan index
  for (uint32_t scan = 0; scan < 20; ++scan) {
    stamps_ns.push_back(int64_t{1'700'000'000'123'456'789} + int64_t{scan} * 100'000'000);
    std::vector<Eigen::Vector3d> points(8000);
    std::vector<double> intensity(points.size());
    std::vector<float> ranges(points.size()), times(points.size());
    std::vector<uint16_t> rings(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      points[i] = Eigen::Vector3d(u(rng), u(rng), u(rng));
      intensity[i] = static_cast<double>(scan * 10000 + i);
      ranges[i] = range(rng);
      times[i] = sweep(rng);
      rings[i] = static_cast<uint16_t>(i % 64);
      const uint64_t key = VoxelKey(points[i], 0.1);
      auto it = best.find(key);
      const float value = static_cast<float>(intensity[i]);
      if (it == best.end()) {
        best.emplace(key, Best{best.size(), AsStored(points[i]), ranges[i], value, times[i], scan, rings[i]});
      } else if (ranges[i] < it->second.range) {
        it->second = Best{it->second.order, AsStored(points[i]), ranges[i], value, times[i], scan, rings[i]};
      }
    }
    map.Add(points, intensity, scan, &ranges, &times, &rings);
  }
  std::vector<const Best*> expected(best.size());
  for (const auto& [key, b] : best) expected[b.order] = &b;
  const PointCloud cloud = map.ToCloud(0, nullptr, &stamps_ns);
  ASSERT_EQ(cloud.size(), expected.size());
  ASSERT_GT(cloud.size(), 40000u);
  ASSERT_TRUE(cloud.HasField("gps_time"));
  ASSERT_TRUE(cloud.HasField("ring"));
  for (size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_EQ(AsStored(cloud.xyz[i]), expected[i]->xyz) << i;
    ASSERT_EQ(cloud.Field("intensity")[i], expected[i]->intensity) << i;
    ASSERT_EQ(cloud.Field("scan_index")[i], expected[i]->scan) << i;
    ASSERT_EQ(cloud.Field("ring")[i], expected[i]->ring) << i;
    // The scan's stamp (1.7e9 s: a double's step there is 0.24 µs) plus the point's time.
    const double stamp_s = 1'700'000'000.123456789 + 0.1 * expected[i]->scan;
    ASSERT_NEAR(cloud.Field("gps_time")[i], stamp_s + expected[i]->time, 1e-6) << i;
  }
  // Without the scans' stamps there is no absolute time to give.
  EXPECT_FALSE(map.ToCloud().HasField("gps_time"));
}

// Hits against a brute-force count per voxel, and the rarely-hit filter
// against its definition: a voxel stays when its hits reach the fraction of
// its most-hit face, edge or corner neighbour.
TEST(VoxelMap, CountsHitsAndLeavesOutVoxelsFarLessHitThanANeighbour) {
  const double voxel = 0.1;
  std::mt19937 rng(5);
  // A plane z = 0.05 sampled densely with noise: its voxels (z in [0, 0.1))
  // get most hits; the noise reaches the layers above and below, rarely.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.03);
  VoxelMap map(voxel);
  std::map<uint64_t, uint32_t> hits;
  for (uint32_t scan = 0; scan < 10; ++scan) {
    std::vector<Eigen::Vector3d> points(4000);
    for (auto& p : points) {
      p = Eigen::Vector3d(u(rng), u(rng), 0.05 + noise(rng));
      ++hits[VoxelKey(p, voxel)];
    }
    map.Add(points, {}, scan);
  }
  ASSERT_EQ(map.size(), hits.size());
  const PointCloud all = map.ToCloud();
  for (size_t k = 0; k < map.size(); ++k) ASSERT_EQ(map.hits(k), hits.at(VoxelKey(all.xyz[k], voxel))) << k;

  const double fraction = 0.2;
  size_t dropped = 0;
  const PointCloud kept = map.ToCloud(fraction, &dropped);
  std::set<uint64_t> kept_keys;
  for (const auto& p : kept.xyz) kept_keys.insert(VoxelKey(p, voxel));
  size_t expected_dropped = 0, off_plane_kept = 0;
  for (const auto& [key, n] : hits) {
    const Eigen::Vector3i v = VoxelOfKey(key);
    uint32_t most = 0;
    for (const auto& [other, m] : hits) {
      const Eigen::Vector3i d = VoxelOfKey(other) - v;
      if (d.cwiseAbs().maxCoeff() == 1) most = std::max(most, m);
    }
    const bool keep = n >= fraction * most;
    EXPECT_EQ(kept_keys.count(key), keep ? 1u : 0u) << v.transpose();
    if (!keep) ++expected_dropped;
    if (keep && v.z() != 0) ++off_plane_kept;
  }
  EXPECT_EQ(dropped, expected_dropped);
  EXPECT_EQ(kept.size() + dropped, map.size());
  // The plane's 400 voxels stay; of the noise layers above and below (about
  // 10 % of the points, ~10 hits per voxel against ~90) almost none do.
  EXPECT_GT(dropped, 350u);
  EXPECT_LT(off_plane_kept, 20u);
}

}  // namespace forestinv::odometry
