#include "forestinv/trees/cluster_axis.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <random>

#include "trees/cluster_test_points.hpp"

namespace forestinv::trees {
namespace {

using cluster_testing::Cylinder;

std::vector<uint32_t> All(size_t n) {
  std::vector<uint32_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0u);
  return idx;
}

TEST(ClusterAxisTest, LeaningCylinderGivesItsAxis) {
  std::mt19937_64 rng(1);
  PointCloud map = cluster_testing::EmptyMap();
  Cylinder c;
  c.base_m = Eigen::Vector3d(612000.0, 6712000.0, 0);
  c.axis = cluster_testing::Leaning(12, 40);
  c.radius_m = 0.15;
  c.height_from_m = 0.5;
  c.height_to_m = 3.0;
  cluster_testing::AddCylinder(&map, c, 0, &rng);
  const AxisLine line = FitAxisLine(map.xyz, All(map.size()));
  EXPECT_TRUE(line.line_like);
  EXPECT_GT(line.direction.z(), 0);
  EXPECT_GT(line.direction.dot(c.axis), std::cos(1.0 * cluster_testing::kPi / 180));
  // The whole circumference was seen: the centroid is on the axis.
  EXPECT_LT((line.AtZ(1.3) - c.AxisAt(1.3)).norm(), 0.02);
  EXPECT_LT(line.DistanceTo(c.AxisAt(0.2)), 0.02);
  const Eigen::Vector3d across = c.axis.cross(Eigen::Vector3d::UnitX()).normalized();
  EXPECT_NEAR(line.DistanceTo(c.AxisAt(1.0) + 0.15 * across), 0.15, 0.02);
  // The rim reaches r·sin(lean) beyond the axis' height range.
  EXPECT_NEAR(line.min_z_m, 0.5 - 0.15 * std::sin(12 * cluster_testing::kPi / 180), 0.02);
  EXPECT_NEAR(line.max_z_m, 3.0 + 0.15 * std::sin(12 * cluster_testing::kPi / 180), 0.02);
  EXPECT_EQ(line.num_points, map.size());
}

TEST(ClusterAxisTest, BlobsAreVerticalAndTinyInputsAreSafe) {
  std::mt19937_64 rng(2);
  PointCloud map = cluster_testing::EmptyMap();
  // A short fat piece (0.1 m of a 0.3 m radius stem) is not elongated upwards.
  Cylinder c;
  c.radius_m = 0.3;
  c.height_from_m = 1.0;
  c.height_to_m = 1.1;
  cluster_testing::AddCylinder(&map, c, 0, &rng);
  const AxisLine blob = FitAxisLine(map.xyz, All(map.size()));
  EXPECT_FALSE(blob.line_like);
  EXPECT_EQ(blob.direction, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(FitAxisLine(map.xyz, {}).num_points, 0u);
  const AxisLine two = FitAxisLine(map.xyz, {0, 1});
  EXPECT_EQ(two.num_points, 2u);
  EXPECT_FALSE(two.line_like);
  EXPECT_TRUE(two.centroid_m.isApprox((map.xyz[0] + map.xyz[1]) / 2));
}

TEST(ClusterAxisTest, AtZOnAHorizontalLineIsTheCentroid) {
  AxisLine line;
  line.centroid_m = Eigen::Vector3d(1, 2, 3);
  line.direction = Eigen::Vector3d::UnitX();
  EXPECT_EQ(line.AtZ(10), line.centroid_m);
  EXPECT_NEAR(line.DistanceTo(Eigen::Vector3d(5, 2, 4)), 1.0, 1e-12);
}

}  // namespace
}  // namespace forestinv::trees
