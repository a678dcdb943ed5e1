#include "forestinv/segment/voxel_grid.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(size_t n, double extent, const Eigen::Vector3d& offset, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, extent);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) q = offset + Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

TEST(VoxelGridTest, EveryPointInItsVoxelWithExactMoments) {
  // UTM-like offsets: moments about voxel centres keep the covariance exact.
  const auto points = RandomPoints(5000, 2.0, Eigen::Vector3d(612345.0, 6543210.0, 150.0), 1);
  const VoxelGrid grid(points, 0.25);
  ASSERT_EQ(grid.num_points(), points.size());
  size_t total = 0;
  for (size_t v = 0; v < grid.num_voxels(); ++v) {
    const Eigen::Vector3d c = grid.Centre(v);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    const uint32_t b = grid.voxel_begin(v), e = grid.voxel_begin(v + 1);
    ASSERT_LT(b, e);
    for (uint32_t k = b; k < e; ++k) {
      const uint32_t i = grid.point_order()[k];
      EXPECT_EQ(grid.voxel_of_point()[i], v);
      EXPECT_LE((points[i] - c).cwiseAbs().maxCoeff(), 0.125 + 1e-6);
      mean += points[i];
      if (k > b) {
        EXPECT_LT(grid.point_order()[k - 1], i);  // by index within a voxel
      }
    }
    mean /= e - b;
    EXPECT_EQ(grid.moments(v).count, e - b);
    EXPECT_LT((grid.Mean(v) - mean).norm(), 1e-6);
    total += e - b;
  }
  EXPECT_EQ(total, points.size());
}

TEST(VoxelGridTest, NeighboursAreTheBallOfVoxelsAndFindAgrees) {
  const auto points = RandomPoints(3000, 1.5, Eigen::Vector3d::Zero(), 2);
  const VoxelGrid grid(points, 0.1);
  for (size_t v = 0; v < grid.num_voxels(); v += 37) {
    const Eigen::Vector3i c = grid.Cell(v);
    std::set<size_t> got;
    grid.ForEachNeighbour(v, 2, 5, [&](size_t u) { EXPECT_TRUE(got.insert(u).second); });
    std::set<size_t> want;
    for (size_t u = 0; u < grid.num_voxels(); ++u) {
      if ((grid.Cell(u) - c).squaredNorm() <= 5) want.insert(u);
    }
    EXPECT_EQ(got, want) << "voxel " << v;
    EXPECT_EQ(grid.Find(c.x(), c.y(), c.z()), static_cast<int64_t>(v));
  }
  EXPECT_EQ(grid.Find(-1, 0, 0), -1);
  EXPECT_EQ(grid.Find(100000, 0, 0), -1);
}

// Two clusters 600 m apart at 0.1 m: 36 M columns, beyond the dense table, so
// the columns are hashed; the neighbours must be the same ball.
TEST(VoxelGridTest, SparseWideMapsUseTheHashedColumns) {
  auto points = RandomPoints(1500, 1.0, Eigen::Vector3d::Zero(), 4);
  const auto far = RandomPoints(1500, 1.0, Eigen::Vector3d(600, 600, 3), 5);
  points.insert(points.end(), far.begin(), far.end());
  const VoxelGrid grid(points, 0.1);
  for (size_t v = 0; v < grid.num_voxels(); v += 29) {
    const Eigen::Vector3i c = grid.Cell(v);
    std::set<size_t> got, want;
    grid.ForEachNeighbour(v, 2, 6, [&](size_t u) { got.insert(u); });
    for (size_t u = 0; u < grid.num_voxels(); ++u) {
      if ((grid.Cell(u) - c).squaredNorm() <= 6) want.insert(u);
    }
    EXPECT_EQ(got, want) << "voxel " << v;
  }
  for (size_t i = 0; i < points.size(); i += 97) {
    const uint32_t v = grid.voxel_of_point()[i];
    EXPECT_LE((points[i] - grid.Centre(v)).cwiseAbs().maxCoeff(), 0.05 + 1e-6);
  }
}

TEST(VoxelGridTest, SameLayoutForOneAndTwoThreads) {
  const auto points = RandomPoints(200000, 5.0, Eigen::Vector3d::Zero(), 3);
  std::vector<uint32_t> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = VoxelGrid(points, 0.1).point_order();
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = VoxelGrid(points, 0.1).point_order();
  }
  EXPECT_EQ(one, two);
}

TEST(VoxelGridTest, EmptyAndBadInput) {
  const VoxelGrid empty({}, 0.1);
  EXPECT_EQ(empty.num_voxels(), 0u);
  EXPECT_THROW(VoxelGrid({Eigen::Vector3d::Zero()}, 0.0), Error);
  EXPECT_THROW(VoxelGrid({Eigen::Vector3d(NAN, 0, 0)}, 0.1), Error);
  EXPECT_THROW(VoxelGrid({Eigen::Vector3d::Zero(), Eigen::Vector3d(1e6, 0, 0)}, 0.1), Error);
}

}  // namespace
}  // namespace forestinv::segment
