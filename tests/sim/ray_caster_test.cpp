#include "forestinv/sim/ray_caster.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "forestinv/core/error.hpp"
#include "sim/ray_test_scenes.hpp"

namespace forestinv::sim {
namespace {

using testing::AddGroundGrid;

// Reference answer in double precision, by testing every primitive, written
// independently of the caster (plane-then-inside-test for triangles).
struct Reference {
  double range = std::numeric_limits<double>::infinity();
  double second_range = std::numeric_limits<double>::infinity();  // next primitive's hit
  uint32_t tag = 0;
  // The ray passes so close to an edge or a sphere's rim that float and
  // double may disagree on whether it hits.
  bool ambiguous = false;
};

Reference BruteForce(const SceneGeometry& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                     double max_range) {
  Reference ref;
  double nearest_borderline = std::numeric_limits<double>::infinity();
  // `margin` > 0: a clean hit; within ±kBorder: a borderline case that only
  // counts if it could be the nearest.
  constexpr double kBorder = 1e-4;
  const auto consider = [&](double t, uint32_t tag, double margin) {
    if (!(t > 1e-5) || t > max_range || margin < -kBorder) return;
    if (margin < kBorder) nearest_borderline = std::min(nearest_borderline, t);
    if (margin < 0) return;
    if (t < ref.range) {
      ref.second_range = ref.range;
      ref.range = t;
      ref.tag = tag;
    } else if (t < ref.second_range) {
      ref.second_range = t;
    }
  };
  for (size_t i = 0; i < g.triangles.size(); ++i) {
    const Eigen::Vector3d a = g.vertices[g.triangles[i][0]].cast<double>();
    const Eigen::Vector3d b = g.vertices[g.triangles[i][1]].cast<double>();
    const Eigen::Vector3d c = g.vertices[g.triangles[i][2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double denom = n.dot(d);
    if (std::abs(denom) < 1e-12) continue;
    const double t = n.dot(a - o) / denom;
    const Eigen::Vector3d p = o + t * d;
    // Barycentric coordinates by sub-triangle areas.
    const double area = n.squaredNorm();
    const double wa = n.dot((b - p).cross(c - p)) / area;
    const double wb = n.dot((c - p).cross(a - p)) / area;
    const double wc = 1 - wa - wb;
    consider(t, g.triangle_tags[i], std::min({wa, wb, wc}));
  }
  for (size_t i = 0; i < g.spheres.size(); ++i) {
    const Eigen::Vector3d c = g.spheres[i].head<3>().cast<double>();
    const double r = g.spheres[i].w();
    const double b = (o - c).dot(d);
    const double disc = b * b - ((o - c).squaredNorm() - r * r);
    const double s = std::sqrt(std::max(disc, 0.0));
    const double t = -b - s > 1e-5 ? -b - s : -b + s;
    consider(t, g.sphere_tags[i], disc / (r * r));
  }
  ref.ambiguous = std::isfinite(nearest_borderline) && nearest_borderline <= ref.range + 1e-6;
  return ref;
}

SceneGeometry RandomScene(int num_triangles, int num_spheres, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-10, 10), unit(-1, 1), size(0.01f, 3.0f);
  SceneGeometry g;
  for (int i = 0; i < num_triangles; ++i) {
    const Eigen::Vector3f a(pos(rng), pos(rng), pos(rng));
    const float s = size(rng);
    const uint32_t tag = g.AddTag(SurfaceTag{});
    g.AddTriangle(a, a + s * Eigen::Vector3f(unit(rng), unit(rng), unit(rng)),
                  a + s * Eigen::Vector3f(unit(rng), unit(rng), unit(rng)), tag);
  }
  for (int i = 0; i < num_spheres; ++i) {
    const uint32_t tag = g.AddTag(SurfaceTag{});
    g.AddSphere(Eigen::Vector3f(pos(rng), pos(rng), pos(rng)), 0.05f + 0.5f * size(rng) / 3, tag);
  }
  return g;
}

TEST(RayCasterTest, MatchesBruteForceOnRandomScenes) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const SceneGeometry scene = RandomScene(1500, 800, seed);
    const RayCaster caster(scene);
    ASSERT_EQ(caster.NumPrimitives(), 2300u);
    std::mt19937 rng(100 + seed);
    std::uniform_real_distribution<float> pos(-12, 12), unit(-1, 1), range(1, 40);
    int compared = 0, ambiguous = 0, hits = 0;
    for (int r = 0; r < 4000; ++r) {
      const Eigen::Vector3f o(pos(rng), pos(rng), pos(rng));
      Eigen::Vector3f d(unit(rng), unit(rng), unit(rng));
      if (d.norm() < 0.1f) continue;
      d.normalize();
      const float max_range = range(rng);
      const RayHit hit = caster.Cast(o, d, max_range);
      const Reference ref = BruteForce(scene, o.cast<double>(), d.cast<double>(), max_range);
      if (ref.ambiguous) {
        ++ambiguous;
        continue;
      }
      ++compared;
      const bool ref_hit = std::isfinite(ref.range);
      ASSERT_EQ(hit.hit, ref_hit) << "seed " << seed << " ray " << r << " ref range " << ref.range;
      if (!ref_hit) continue;
      ++hits;
      EXPECT_NEAR(hit.range_m, ref.range, 1e-4 * (1 + ref.range)) << "ray " << r;
      if (ref.second_range - ref.range > 1e-3) {
        EXPECT_EQ(hit.tag, ref.tag) << "seed " << seed << " ray " << r;
      }
      EXPECT_NEAR(hit.normal.norm(), 1.0f, 1e-4f);
      EXPECT_LE(hit.normal.dot(d), 0.0f) << "normal faces the ray origin";
    }
    EXPECT_LT(ambiguous, compared / 100) << "too few clean comparisons";
    EXPECT_GT(hits, compared / 5) << "the scene should be hit often enough to test something";
  }
}

TEST(RayCasterTest, PlaneRangeAndNormalFaceTheOrigin) {
  SceneGeometry g;
  AddGroundGrid(&g, 0.0f, 50, 10, g.AddTag(SurfaceTag{SemanticClass::kGround, -1, 0.2f}));
  const RayCaster caster(g);
  const Eigen::Vector3f down = Eigen::Vector3f(1, 0, -1).normalized();
  RayHit hit = caster.Cast({0.3f, 0.2f, 2}, down, 100);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range_m, 2 * std::sqrt(2.0f), 1e-5);
  EXPECT_NEAR(hit.normal.z(), 1.0f, 1e-6);
  hit = caster.Cast({0.3f, 0.2f, -2}, Eigen::Vector3f::UnitZ(), 100);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range_m, 2.0f, 1e-6);
  EXPECT_NEAR(hit.normal.z(), -1.0f, 1e-6) << "two-sided: the underside faces down";
  EXPECT_FALSE(caster.Cast({0, 0, 2}, -Eigen::Vector3f::UnitZ(), 1.5f).hit) << "beyond max range";
  EXPECT_FALSE(caster.Cast({0, 0, 2}, Eigen::Vector3f::UnitZ(), 100).hit);
}

TEST(RayCasterTest, RaysThroughSharedEdgesAndVerticesDoNotSlipThrough) {
  SceneGeometry g;
  AddGroundGrid(&g, 0.0f, 10, 40, g.AddTag(SurfaceTag{}));  // 0.5 m cells
  const RayCaster caster(g);
  int misses = 0;
  for (int i = -18; i <= 18; ++i) {
    for (int j = -18; j <= 18; ++j) {
      // Exactly over grid vertices, cell edges and cell diagonals.
      for (const Eigen::Vector2f& xy :
           {Eigen::Vector2f(0.5f * i, 0.5f * j), Eigen::Vector2f(0.5f * i + 0.25f, 0.5f * j),
            Eigen::Vector2f(0.5f * i + 0.25f, 0.5f * j + 0.25f)}) {
        if (!caster.Cast({xy.x(), xy.y(), 1.7f}, -Eigen::Vector3f::UnitZ(), 5).hit) ++misses;
      }
    }
  }
  EXPECT_EQ(misses, 0);
}

TEST(RayCasterTest, SpheresFromOutsideAndInside) {
  SceneGeometry g;
  const uint32_t tag = g.AddTag(SurfaceTag{SemanticClass::kFoliage, 7, 0.5f});
  g.AddSphere({10, 0, 0}, 0.5f, tag);
  const RayCaster caster(g);
  RayHit hit = caster.Cast({0, 0, 0}, Eigen::Vector3f::UnitX(), 70);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range_m, 9.5f, 1e-5);
  EXPECT_NEAR(hit.normal.x(), -1.0f, 1e-5);
  EXPECT_EQ(hit.tag, tag);
  hit = caster.Cast({10, 0, 0}, Eigen::Vector3f::UnitY(), 70);
  ASSERT_TRUE(hit.hit) << "from inside, the far side";
  EXPECT_NEAR(hit.range_m, 0.5f, 1e-5);
  EXPECT_NEAR(hit.normal.y(), -1.0f, 1e-5) << "the normal faces the origin";
  // A small sphere far away keeps its radius through float rounding.
  SceneGeometry far;
  far.AddSphere({60, 0, 0}, 0.02f, far.AddTag(SurfaceTag{}));
  const RayCaster far_caster(far);
  hit = far_caster.Cast({0, 0.015f, 0}, Eigen::Vector3f::UnitX(), 70);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.range_m, 60 - std::sqrt(0.02 * 0.02 - 0.015 * 0.015), 2e-4);
  EXPECT_FALSE(far_caster.Cast({0, 0.025f, 0}, Eigen::Vector3f::UnitX(), 70).hit);
}

TEST(RayCasterTest, EmptySceneNeverHits) {
  const RayCaster caster{SceneGeometry{}};
  EXPECT_FALSE(caster.Cast({0, 0, 0}, Eigen::Vector3f::UnitX(), 100).hit);
  EXPECT_EQ(caster.NumNodes(), 0u);
}

TEST(RayCasterTest, RejectsBrokenGeometry) {
  SceneGeometry bad_vertex;
  bad_vertex.AddTag(SurfaceTag{});
  bad_vertex.AddVertex({0, 0, 0});
  bad_vertex.AddIndexedTriangle(0, 1, 2, 0);
  EXPECT_THROW(RayCaster{bad_vertex}, Error);

  SceneGeometry bad_tag;
  bad_tag.AddTriangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 3);
  EXPECT_THROW(RayCaster{bad_tag}, Error);

  SceneGeometry bad_radius;
  bad_radius.AddSphere({0, 0, 0}, 0.0f, bad_radius.AddTag(SurfaceTag{}));
  EXPECT_THROW(RayCaster{bad_radius}, Error);
}

}  // namespace
}  // namespace forestinv::sim
