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

TEST(ClusterAxisTest, OneSidedStemIsCentredByItsSectionCircle) {
  std::mt19937_64 rng(3);
  PointCloud map = cluster_testing::EmptyMap();
  Cylinder c;
  c.base_m = Eigen::Vector3d(5, 5, 0);
  c.axis = cluster_testing::Leaning(8, 120);
  c.radius_m = 0.2;
  c.height_from_m = 0.5;
  c.height_to_m = 3.0;
  c.arc_start_deg = 200;
  c.arc_span_deg = 150;  // seen from one side, as from a path beside it
  cluster_testing::AddCylinder(&map, c, 0, &rng);
  const AxisLine line = FitAxisLine(map.xyz, All(map.size()));
  ASSERT_TRUE(line.line_like);
  EXPECT_NEAR(line.radius_m, 0.2, 0.01);
  EXPECT_LT(line.DistanceTo(c.AxisAt(1.3)), 0.01);
  // The plain centroid would sit ~0.14 m (0.7 r) towards the seen side.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : map.xyz) centroid += p;
  centroid /= static_cast<double>(map.size());
  const Eigen::Vector3d d = c.axis;
  const Eigen::Vector3d off = (centroid - c.base_m) - (centroid - c.base_m).dot(d) * d;
  EXPECT_GT(off.norm(), 0.1);
  // SectionCentre of the lowest half metre, across the known axis.
  std::vector<uint32_t> low;
  for (uint32_t i = 0; i < map.size(); ++i) {
    if (map.Field("height_m")[i] < 1.0) low.push_back(i);
  }
  double radius = 0;
  const Eigen::Vector3d centre = SectionCentre(map.xyz, low, d, 0.02, 0.6, &radius);
  EXPECT_NEAR(radius, 0.2, 0.01);
  EXPECT_LT(((centre - c.base_m) - (centre - c.base_m).dot(d) * d).norm(), 0.01);
}

TEST(ClusterAxisTest, ShortArcsAndNoisyBlobsKeepTheCentroid) {
  std::mt19937_64 rng(4);
  PointCloud map = cluster_testing::EmptyMap();
  Cylinder c;
  c.radius_m = 0.2;
  c.height_from_m = 0.5;
  c.height_to_m = 2.0;
  c.arc_span_deg = 90;  // one scan line's worth of a stem: the centre is not determined
  cluster_testing::AddCylinder(&map, c, 0, &rng);
  const AxisLine arc = FitAxisLine(map.xyz, All(map.size()));
  EXPECT_EQ(arc.radius_m, 0.0);
  PointCloud blob = cluster_testing::EmptyMap();
  cluster_testing::AddClutter(&blob, {0, 0, 1}, {0.5, 0.5, 1.5}, 300, SemanticClass::kTrunk, &rng);
  EXPECT_EQ(FitAxisLine(blob.xyz, All(blob.size())).radius_m, 0.0);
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
