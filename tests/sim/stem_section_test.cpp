#include "forestinv/sim/stem_section.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A vertical prism over the closed polygon `ring` (z = 0 to 2).
SceneGeometry Prism(const std::vector<Eigen::Vector2d>& ring) {
  Tube tube;
  Ring lo, hi;
  for (const Eigen::Vector2d& p : ring) {
    lo.emplace_back(p.x(), p.y(), 0.0);
    hi.emplace_back(p.x(), p.y(), 2.0);
  }
  tube.rings = {lo, hi};
  tube.segment_tags = {0};
  SceneGeometry g;
  g.AddTag({});
  AppendTube(tube, &g);
  return g;
}

TEST(StemSectionTest, SquarePrismCutAnywhereIsTheSquare) {
  const SceneGeometry g = Prism({{1, 1}, {2, 1}, {2, 2}, {1, 2}});
  for (double z : {0.3, 1.0, 1.77}) {
    const SectionMeasure m =
        MeasureSection(g, 0, g.triangles.size(), Eigen::Vector3d(1.5, 1.5, z), Eigen::Vector3d::UnitZ(), 5);
    ASSERT_TRUE(m.valid);
    EXPECT_NEAR(m.girth_m, 4.0, 1e-6);
    EXPECT_NEAR(m.area_m2, 1.0, 1e-6);
    EXPECT_NEAR((m.centroid_m - Eigen::Vector3d(1.5, 1.5, z)).norm(), 0.0, 1e-6);
  }
}

TEST(StemSectionTest, TiltedPlaneCutsALongerSection) {
  const SceneGeometry g = Prism({{-1, -1}, {1, -1}, {1, 1}, {-1, 1}});
  // Plane tilted 30° about y: the x extent stretches by 1/cos 30°.
  const double a = 30 * kPi / 180;
  const SectionMeasure m = MeasureSection(g, 0, g.triangles.size(), Eigen::Vector3d(0, 0, 1),
                                          Eigen::Vector3d(std::sin(a), 0, std::cos(a)), 5);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.girth_m, 2 * 2 + 2 * 2 / std::cos(a), 1e-6);
}

TEST(StemSectionTest, TheTapeBridgesAFurrow) {
  // A square with a deep notch: the hull (tape) ignores the notch.
  const SceneGeometry g = Prism({{0, 0}, {1, 0}, {1, 1}, {0.5, 0.3}, {0, 1}});
  const SectionMeasure m =
      MeasureSection(g, 0, g.triangles.size(), Eigen::Vector3d(0.5, 0.5, 1), Eigen::Vector3d::UnitZ(), 5);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.girth_m, 4.0, 1e-6);
}

TEST(StemSectionTest, FarCutsAreIgnoredAndEmptyCutsInvalid) {
  const SceneGeometry g = Prism({{10, 0}, {11, 0}, {11, 1}, {10, 1}});
  EXPECT_FALSE(
      MeasureSection(g, 0, g.triangles.size(), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ(), 2.0)
          .valid);
  EXPECT_FALSE(
      MeasureSection(g, 0, g.triangles.size(), Eigen::Vector3d(10.5, 0.5, 5), Eigen::Vector3d::UnitZ(), 20.0)
          .valid);
}

}  // namespace
}  // namespace forestinv::sim
