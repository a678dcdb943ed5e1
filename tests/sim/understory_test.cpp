#include "forestinv/sim/understory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Fixture {
  config::SceneOptions options;
  Terrain terrain;
  KeepOutCorridor corridor;
  UnderstoryContext context;
  explicit Fixture(const config::SceneOptions& o)
      : options(o), terrain(o, 5), corridor({{-30, 0}, {30, 0}}, 1.5) {
    context.options = &options;
    context.terrain = &terrain;
    context.corridor = &corridor;
    context.stems = {{Eigen::Vector2d(5, 5), 0.2}, {Eigen::Vector2d(-7, 4), 0.15}};
    context.seed = 21;
  }
};

config::SceneOptions Plot(double size_m) {
  config::SceneOptions o;
  o.plot_size_x_m = size_m;
  o.plot_size_y_m = size_m;
  o.slope_deg = 10;
  return o;
}

TEST(UnderstoryTest, ShrubsAreFoliageOnTheGroundOutsideTheCorridor) {
  Fixture f(Plot(40));
  SceneGeometry g;
  AppendShrubs(f.context, &g);
  EXPECT_GT(g.spheres.size(), 4.0 * 16 * 20);  // 64 shrubs × ≥ 20 spheres
  for (size_t i = 0; i < g.spheres.size(); ++i) {
    const Eigen::Vector4f& s = g.spheres[i];
    const SurfaceTag& tag = g.tags[g.sphere_tags[i]];
    EXPECT_EQ(tag.semantic_class, SemanticClass::kFoliage);
    EXPECT_EQ(tag.tree_id, -1);
    const double above = s.z() - f.terrain.HeightAt(s.x(), s.y());
    EXPECT_GE(above, -1e-3);
    EXPECT_LE(above, 1.8 + 1e-3);
    EXPECT_GE(std::abs(s.y()), 1.5 - 1e-3);  // the corridor along y = 0
  }
}

TEST(UnderstoryTest, SaplingsAreThinFoliageStemsWithTruth) {
  Fixture f(Plot(40));
  SceneGeometry g;
  const std::vector<TreeTruth> saplings = AppendSaplings(f.context, &g);
  EXPECT_NEAR(static_cast<double>(saplings.size()), 2.0 * 16, 12);
  for (const TreeTruth& t : saplings) {
    EXPECT_TRUE(t.sapling);
    EXPECT_EQ(t.tree_id, -1);
    EXPECT_GE(t.dbh_cm, 0.95);
    EXPECT_LE(t.dbh_cm, 5.1);
    EXPECT_GE(t.height_m, 2.0);
    EXPECT_LE(t.height_m, 5.0);
    EXPECT_NEAR(t.z_base_m, f.terrain.HeightAt(t.x_m, t.y_m), 1e-9);
    EXPECT_NEAR((t.breast_height_centre_m.head<2>() - Eigen::Vector2d(t.x_m, t.y_m)).norm(),
                1.3 * std::sin(t.lean_deg * kPi / 180), 1e-3);
    EXPECT_GE(f.corridor.DistanceToPath(Eigen::Vector2d(t.x_m, t.y_m)), 1.5 + 0.7);
    EXPECT_FALSE(f.context.HitsStem(Eigen::Vector2d(t.x_m, t.y_m), 0.0, 0.5));
  }
  for (uint32_t t : g.triangle_tags) {
    EXPECT_EQ(g.tags[t].semantic_class, SemanticClass::kFoliage);
    EXPECT_EQ(g.tags[t].tree_id, -1);
  }
  for (uint32_t t : g.sphere_tags) EXPECT_EQ(g.tags[t].semantic_class, SemanticClass::kFoliage);
}

TEST(UnderstoryTest, GrassTuftsAreShortTrianglesClassedByHeight) {
  config::SceneOptions o = Plot(10);
  o.grass_blades_per_m2 = 20;
  Fixture f(o);
  SceneGeometry g;
  AppendGrass(f.context, &g);
  EXPECT_NEAR(static_cast<double>(g.triangles.size()), 3.0 * 20 * 100, 3.0);
  int ground = 0, foliage = 0;
  for (size_t i = 0; i < g.triangles.size(); ++i) {
    const Eigen::Vector3f tip = g.vertices[g.triangles[i][2]];
    const Eigen::Vector3f root = g.vertices[g.triangles[i][0]];
    const double height = tip.z() - root.z();
    EXPECT_GT(height, 0.02);
    EXPECT_LT(height, 0.31);
    EXPECT_NEAR(root.z(), f.terrain.HeightAt(root.x(), root.y()) - 0.01, 0.01);
    const SemanticClass c = g.tags[g.triangle_tags[i]].semantic_class;
    if (c == SemanticClass::kGround) {
      ++ground;
      EXPECT_LT(height, 0.1 + 0.011);
    } else {
      ASSERT_EQ(c, SemanticClass::kFoliage);
      ++foliage;
    }
  }
  EXPECT_GT(ground, 0);
  EXPECT_GT(foliage, 0);
}

}  // namespace
}  // namespace forestinv::sim
