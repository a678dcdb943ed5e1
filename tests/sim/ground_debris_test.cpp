#include "forestinv/sim/ground_debris.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::sim {
namespace {

struct Fixture {
  config::SceneOptions options;
  Terrain terrain;
  KeepOutCorridor corridor;
  UnderstoryContext context;
  explicit Fixture(const config::SceneOptions& o)
      : options(o), terrain(o, 8), corridor({{0, -60}, {0, 60}}, 2.0) {
    context.options = &options;
    context.terrain = &terrain;
    context.corridor = &corridor;
    for (int i = -4; i <= 4; ++i) context.stems.push_back({Eigen::Vector2d(10.0 * i, 7.0), 0.2});
    context.seed = 33;
  }
};

config::SceneOptions Hectare() {
  config::SceneOptions o;
  o.plot_size_x_m = 100;
  o.plot_size_y_m = 100;
  o.slope_deg = 8;
  o.logs_per_ha = 40;
  o.rocks_per_ha = 60;
  return o;
}

TEST(GroundDebrisTest, LogsLieOnTheGroundClearOfStemsAndCorridor) {
  Fixture f(Hectare());
  SceneGeometry g;
  AppendLogs(f.context, &g);
  // 12-sided tubes of 4–16 bands plus two caps: 120–408 triangles a log.
  EXPECT_GT(g.triangles.size(), 30u * 120);
  EXPECT_LT(g.triangles.size(), 40u * 408 + 1);
  int below = 0;
  for (size_t i = 0; i < g.vertices.size(); ++i) {
    const Eigen::Vector3f& v = g.vertices[i];
    const double above = v.z() - f.terrain.HeightAt(v.x(), v.y());
    EXPECT_GT(above, -0.2);  // sunk by at most 30 % of a 40 cm log, plus slope
    EXPECT_LT(above, 0.6);
    below += above < 0;
    // Corridor x = 0, radius 2: the axis stays 2 + r away, ring points are ≤ 1.07 r off it.
    EXPECT_GE(std::abs(v.x()), 2.0 - 0.02);
  }
  EXPECT_GT(below, 0);  // partly sunk into the litter
  for (uint32_t t : g.triangle_tags) {
    EXPECT_EQ(g.tags[t].semantic_class, SemanticClass::kOther);
    EXPECT_EQ(g.tags[t].tree_id, -1);
  }
}

TEST(GroundDebrisTest, RocksAreLowBlobsPartlyBuried) {
  Fixture f(Hectare());
  SceneGeometry g;
  AppendRocks(f.context, &g);
  EXPECT_EQ(g.triangles.size() % 80, 0u);
  const size_t rocks = g.triangles.size() / 80;
  EXPECT_NEAR(static_cast<double>(rocks), 60.0, 6.0);
  for (size_t r = 0; r < rocks; ++r) {
    double lo = 1e9, hi = -1e9;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int k = 0; k < 42; ++k) {
      const Eigen::Vector3f& v = g.vertices[42 * r + k];
      lo = std::min(lo, static_cast<double>(v.z()));
      hi = std::max(hi, static_cast<double>(v.z()));
      centre += v.head<2>().cast<double>() / 42;
    }
    const double ground = f.terrain.HeightAt(centre.x(), centre.y());
    EXPECT_LT(lo, ground);
    EXPECT_GT(hi, ground);
    EXPECT_LT(hi - ground, 0.6 * 1.2 * 1.1);
    EXPECT_FALSE(f.context.HitsStem(centre, 0.1, 0.0));
    EXPECT_FALSE(f.corridor.Blocks(centre, 0.1));
  }
}

}  // namespace
}  // namespace forestinv::sim
