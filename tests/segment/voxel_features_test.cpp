#include "forestinv/segment/voxel_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace forestinv::segment {
namespace {

// Features of the voxel holding `probe` (the first point), over a cloud.
VoxelFeatures At(const std::vector<Eigen::Vector3d>& points, double voxel_m, double radius_m) {
  const VoxelGrid grid(points, voxel_m);
  return ComputeVoxelFeatures(grid, radius_m, 8)[grid.voxel_of_point()[0]];
}

TEST(VoxelFeaturesTest, PlaneLineAndBall) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> wall, line, ball, floor;
  wall.emplace_back(0, 0, 0);
  line.emplace_back(0, 0, 0);
  ball.emplace_back(0, 0, 0);
  floor.emplace_back(0, 0, 0);
  for (int i = 0; i < 20000; ++i) {
    wall.emplace_back(u(rng), 0.001 * u(rng), u(rng));   // a vertical plane, normal along y
    line.emplace_back(0.002 * u(rng), 0.002 * u(rng), u(rng));  // a vertical line
    floor.emplace_back(u(rng), u(rng), 0.001 * u(rng));  // a horizontal plane
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() < 0.5) ball.push_back(d);
  }
  const VoxelFeatures w = At(wall, 0.08, 0.2);
  EXPECT_TRUE(w.valid());
  EXPECT_FALSE(w.linear());
  EXPECT_LT(w.normal_z, 0.05);
  EXPECT_LT(w.scatter, 0.01);
  EXPECT_GT(w.planarity, 0.6);
  const VoxelFeatures l = At(line, 0.08, 0.2);
  EXPECT_TRUE(l.linear());
  EXPECT_GT(l.axis_z, 0.99);
  EXPECT_GT(l.linearity, 0.95);
  const VoxelFeatures f = At(floor, 0.08, 0.2);
  EXPECT_GT(f.normal_z, 0.99);
  const VoxelFeatures b = At(ball, 0.08, 0.2);
  EXPECT_GT(b.scatter, 0.25);  // isotropic: 1/3
  // σ along the main axis of a 0.2 m ball of voxels: about 0.2 / √5.
  EXPECT_NEAR(b.sigma_m, 0.2 / std::sqrt(5.0), 0.03);
}

TEST(VoxelFeaturesTest, SparseNeighbourhoodsHaveNone) {
  const std::vector<Eigen::Vector3d> few = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.01, 0}, {0, 0, 0.01}};
  const VoxelGrid grid(few, 0.08);
  for (const auto& f : ComputeVoxelFeatures(grid, 0.2, 8)) EXPECT_FALSE(f.valid());
}

}  // namespace
}  // namespace forestinv::segment
