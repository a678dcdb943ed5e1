#include "forestinv/sim/tube_mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TubeMeshTest, CircularRingsHaveTheCircleGirth) {
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {0, 0.2, 1}, {0, 0.6, 2}};
  const std::vector<Ring> rings = CircularRings(centres, {0.1, 0.08, 0.05}, 12);
  ASSERT_EQ(rings.size(), 3u);
  const double radii[] = {0.1, 0.08, 0.05};
  for (size_t i = 0; i < rings.size(); ++i) {
    double perimeter = 0;
    for (size_t k = 0; k < rings[i].size(); ++k) {
      perimeter += (rings[i][(k + 1) % rings[i].size()] - rings[i][k]).norm();
    }
    EXPECT_NEAR(perimeter, 2 * kPi * radii[i], 1e-12);
  }
}

TEST(TubeMeshTest, TubeTrianglesFaceOutwardsAndCapsClose) {
  const std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {0, 0, 1}};
  Tube tube;
  tube.rings = CircularRings(centres, {0.5, 0.5}, 16);
  tube.segment_tags = {3};
  tube.cap_bottom = tube.cap_top = true;
  tube.bottom_apex = Eigen::Vector3d(0, 0, -0.2);
  tube.top_apex = Eigen::Vector3d(0, 0, 1.2);
  tube.bottom_tag = tube.top_tag = 3;
  SceneGeometry g;
  for (int i = 0; i < 4; ++i) g.AddTag({});
  EXPECT_EQ(AppendTube(tube, &g), 0u);
  EXPECT_EQ(g.triangles.size(), 16u * 2 + 16 * 2);
  for (size_t i = 0; i < g.triangles.size(); ++i) {
    const Eigen::Vector3f a = g.vertices[g.triangles[i][0]], b = g.vertices[g.triangles[i][1]],
                          c = g.vertices[g.triangles[i][2]];
    const Eigen::Vector3f centroid = (a + b + c) / 3;
    const Eigen::Vector3f outward = centroid - Eigen::Vector3f(0, 0, 0.5);
    EXPECT_GT((b - a).cross(c - a).dot(outward), 0) << i;
    EXPECT_EQ(g.triangle_tags[i], 3u);
  }
}

}  // namespace
}  // namespace forestinv::sim
