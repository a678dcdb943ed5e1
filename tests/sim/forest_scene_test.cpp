#include "forestinv/sim/forest_scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <chrono>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/keep_out.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// A lawn-mower path across the default 25 m plot.
std::vector<Eigen::Vector2d> SurveyPath() {
  return {{-14, -8}, {14, -8}, {14, 0}, {-14, 0}, {-14, 8}, {14, 8}};
}

std::vector<TreeTruth> InventoryTrees(const ForestScene& s) {
  std::vector<TreeTruth> out;
  for (const TreeTruth& t : s.trees) {
    if (!t.sapling) out.push_back(t);
  }
  return out;
}

TEST(ForestSceneTest, DefaultBirchPlot) {
  const config::SceneOptions o;
  const Terrain terrain(o, 1);
  const auto start = Clock::now();
  const ForestScene s = GenerateForest(o, terrain, SurveyPath(), 1.0, 1);
  const double seconds = Seconds(start);
  const std::vector<TreeTruth> trees = InventoryTrees(s);
  std::printf(
      "[ scene    ] 25 x 25 m birch: %zu trees, %zu saplings, %zu triangles, %zu spheres, "
      "%zu primitives, %.2f s\n",
      trees.size(), s.trees.size() - trees.size(), s.geometry.triangles.size(), s.geometry.spheres.size(),
      s.geometry.NumPrimitives(), seconds);
  // 400 stems/ha on 625 m²: 25 stems.
  EXPECT_EQ(trees.size(), 25u);
  EXPECT_LT(s.geometry.NumPrimitives(), 2000000u);
  EXPECT_GT(s.geometry.NumPrimitives(), 200000u);
  // Ids 1..N in x-then-y order, each tree's truth consistent with the terrain.
  for (size_t i = 0; i < trees.size(); ++i) {
    EXPECT_EQ(trees[i].tree_id, static_cast<int32_t>(i + 1));
    if (i > 0) {
      EXPECT_LE(trees[i - 1].x_m, trees[i].x_m);
    }
    EXPECT_NEAR(trees[i].z_base_m, terrain.HeightAt(trees[i].x_m, trees[i].y_m), 1e-9);
    EXPECT_GE(trees[i].dbh_cm, o.dbh_min_cm - 0.5);
    EXPECT_LE(trees[i].dbh_cm, o.dbh_max_cm * 1.05 + 0.6);
    EXPECT_GT(trees[i].height_m, 8);
  }
}

TEST(ForestSceneTest, EveryPrimitiveHasAClassAndTreeIdsMatchTheTruth) {
  config::SceneOptions o;
  o.species = "conifer";
  o.fork_fraction = 0.3;
  const Terrain terrain(o, 2);
  const ForestScene s = GenerateForest(o, terrain, {}, 0.0, 2);
  const int n = static_cast<int>(InventoryTrees(s).size());
  ASSERT_EQ(s.geometry.triangle_tags.size(), s.geometry.triangles.size());
  ASSERT_EQ(s.geometry.sphere_tags.size(), s.geometry.spheres.size());
  std::vector<int> trunk_per_tree(n + 1, 0), foliage_per_tree(n + 1, 0);
  int classes[kNumSemanticClasses] = {};
  const auto count = [&](uint32_t tag_index) {
    ASSERT_LT(tag_index, s.geometry.tags.size());
    const SurfaceTag& tag = s.geometry.tags[tag_index];
    ASSERT_NE(tag.semantic_class, SemanticClass::kUnlabelled);
    ++classes[static_cast<int>(tag.semantic_class)];
    ASSERT_GE(tag.tree_id, -1);
    ASSERT_LE(tag.tree_id, n);
    if (tag.tree_id > 0 && tag.semantic_class == SemanticClass::kTrunk) ++trunk_per_tree[tag.tree_id];
    if (tag.tree_id > 0 && tag.semantic_class == SemanticClass::kFoliage) ++foliage_per_tree[tag.tree_id];
    // Only trees' wood and crowns carry a tree id.
    if (tag.semantic_class == SemanticClass::kGround || tag.semantic_class == SemanticClass::kOther) {
      ASSERT_EQ(tag.tree_id, -1);
    }
  };
  for (uint32_t t : s.geometry.triangle_tags) count(t);
  for (uint32_t t : s.geometry.sphere_tags) count(t);
  for (int c = 1; c < kNumSemanticClasses; ++c)
    EXPECT_GT(classes[c], 0) << SemanticClassName(static_cast<SemanticClass>(c));
  for (int id = 1; id <= n; ++id) {
    EXPECT_GT(trunk_per_tree[id], 1000) << id;
    EXPECT_GT(foliage_per_tree[id], 500) << id;
  }
}

TEST(ForestSceneTest, NoStemReachesIntoTheKeepOutCorridor) {
  config::SceneOptions o;
  o.density_stems_per_ha = 800;
  o.lean_max_deg = 10;
  const Terrain terrain(o, 3);
  const std::vector<Eigen::Vector2d> path = SurveyPath();
  const double radius = 1.2;
  const ForestScene s = GenerateForest(o, terrain, path, radius, 3);
  const KeepOutCorridor corridor(path, radius);
  // Check the geometry itself: no trunk, sapling, log or rock vertex in the
  // corridor below 2 m above the ground.
  int checked = 0;
  for (size_t i = 0; i < s.geometry.triangles.size(); ++i) {
    const SurfaceTag& tag = s.geometry.tags[s.geometry.triangle_tags[i]];
    if (tag.semantic_class == SemanticClass::kGround) continue;
    const bool tree_wood = tag.semantic_class == SemanticClass::kTrunk;
    const bool debris = tag.semantic_class == SemanticClass::kOther;
    if (!tree_wood && !debris) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f v = s.geometry.vertices[s.geometry.triangles[i][k]];
      if (v.z() - terrain.HeightAt(v.x(), v.y()) > 2.0) continue;
      ++checked;
      ASSERT_GE(corridor.DistanceToPath(v.head<2>().cast<double>()), radius - 1e-3)
          << "vertex " << v.transpose() << " class " << SemanticClassName(tag.semantic_class);
    }
  }
  EXPECT_GT(checked, 10000);
  for (const TreeTruth& t : s.trees) {
    EXPECT_GE(corridor.DistanceToPath(Eigen::Vector2d(t.x_m, t.y_m)), radius);
  }
}

TEST(ForestSceneTest, SameSeedSameSceneOtherSeedOtherScene) {
  const config::SceneOptions o;
  const Terrain terrain(o, 4);
  const ForestScene a = GenerateForest(o, terrain, SurveyPath(), 1.0, 4);
  const ForestScene b = GenerateForest(o, terrain, SurveyPath(), 1.0, 4);
  ASSERT_EQ(a.geometry.vertices.size(), b.geometry.vertices.size());
  ASSERT_EQ(a.geometry.triangles.size(), b.geometry.triangles.size());
  ASSERT_EQ(a.geometry.spheres.size(), b.geometry.spheres.size());
  ASSERT_EQ(a.geometry.tags.size(), b.geometry.tags.size());
  EXPECT_TRUE(a.geometry.vertices == b.geometry.vertices);
  EXPECT_TRUE(a.geometry.triangles == b.geometry.triangles);
  EXPECT_TRUE(a.geometry.spheres == b.geometry.spheres);
  EXPECT_TRUE(a.geometry.triangle_tags == b.geometry.triangle_tags);
  EXPECT_TRUE(a.geometry.sphere_tags == b.geometry.sphere_tags);
  ASSERT_EQ(a.trees.size(), b.trees.size());
  for (size_t i = 0; i < a.trees.size(); ++i) {
    EXPECT_EQ(a.trees[i].dbh_cm, b.trees[i].dbh_cm);
    EXPECT_EQ(a.trees[i].x_m, b.trees[i].x_m);
  }
  const ForestScene c = GenerateForest(o, terrain, SurveyPath(), 1.0, 5);
  EXPECT_NE(a.trees.front().x_m, c.trees.front().x_m);
}

TEST(ForestSceneTest, ResultDoesNotDependOnTheThreadCount) {
  config::SceneOptions o;
  o.grass_blades_per_m2 = 2;
  const Terrain terrain(o, 12);
  ForestScene serial;
  {
    const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    serial = GenerateForest(o, terrain, SurveyPath(), 1.0, 12);
  }
  const ForestScene parallel = GenerateForest(o, terrain, SurveyPath(), 1.0, 12);
  EXPECT_TRUE(serial.geometry.vertices == parallel.geometry.vertices);
  EXPECT_TRUE(serial.geometry.spheres == parallel.geometry.spheres);
  EXPECT_TRUE(serial.geometry.triangle_tags == parallel.geometry.triangle_tags);
}

TEST(ForestSceneTest, StemsReachBelowTheGroundAllAroundOnSteepSlopes) {
  config::SceneOptions o;
  o.slope_deg = 30;
  o.micro_relief_m = 0.1;
  o.buttress_flare = 0.8;
  o.lean_max_deg = 12;
  const Terrain terrain(o, 13);
  const ForestScene s = GenerateForest(o, terrain, {}, 0.0, 13);
  const std::vector<TreeTruth> trees = InventoryTrees(s);
  // Per tree and 45° sector around its ground point: the lowest stem vertex
  // there is under the terrain, so no gap opens between stem and ground.
  std::vector<std::array<double, 8>> lowest(trees.size());
  for (auto& l : lowest) l.fill(1e9);
  for (size_t i = 0; i < s.geometry.triangles.size(); ++i) {
    const SurfaceTag& tag = s.geometry.tags[s.geometry.triangle_tags[i]];
    if (tag.semantic_class != SemanticClass::kTrunk || tag.tree_id < 1) continue;
    const TreeTruth& t = trees[tag.tree_id - 1];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f v = s.geometry.vertices[s.geometry.triangles[i][k]];
      const double dx = v.x() - t.x_m, dy = v.y() - t.y_m;
      if (std::hypot(dx, dy) > 0.6 || v.z() > t.z_base_m + 1.0) continue;
      const int sector = static_cast<int>(std::floor((std::atan2(dy, dx) + kPi) / (kPi / 4))) % 8;
      auto& low = lowest[tag.tree_id - 1][sector];
      low = std::min(low, v.z() - terrain.HeightAt(v.x(), v.y()));
    }
  }
  for (size_t i = 0; i < trees.size(); ++i) {
    for (int k = 0; k < 8; ++k) EXPECT_LT(lowest[i][k], 0.0) << "tree " << i + 1 << " sector " << k;
  }
}

TEST(ForestSceneTest, StemsDoNotIntersect) {
  config::SceneOptions o;
  o.density_stems_per_ha = 1500;
  o.min_spacing_m = 0.6;
  o.lean_max_deg = 15;
  const Terrain terrain(o, 6);
  const ForestScene s = GenerateForest(o, terrain, {}, 0.0, 6);
  const std::vector<TreeTruth> trees = InventoryTrees(s);
  // Breast-height sections of any two trees are apart by more than their radii.
  for (size_t i = 0; i < trees.size(); ++i) {
    for (size_t j = i + 1; j < trees.size(); ++j) {
      const double d = (trees[i].breast_height_centre_m - trees[j].breast_height_centre_m).head<2>().norm();
      EXPECT_GT(d, (trees[i].dbh_cm + trees[j].dbh_cm) / 200) << trees[i].tree_id << " " << trees[j].tree_id;
    }
  }
}

TEST(ForestSceneTest, DbhTruthFollowsTheWeibull) {
  config::SceneOptions o;
  o.plot_size_x_m = 60;
  o.plot_size_y_m = 60;
  o.shrubs_per_100m2 = 0;
  o.grass_blades_per_m2 = 0;
  const Terrain terrain(o, 7);
  const ForestScene s = GenerateForest(o, terrain, {}, 0.0, 7);
  const std::vector<TreeTruth> trees = InventoryTrees(s);
  ASSERT_EQ(trees.size(), 144u);
  double mean = 0;
  for (const TreeTruth& t : trees) mean += t.dbh_cm / trees.size();
  // Truncated Weibull(3, 25) on [14, 33] has mean ≈ 23.4 cm; the mesh truth
  // adds ellipse and bark girth (a few mm). Standard error ≈ 0.4 cm.
  EXPECT_NEAR(mean, 23.4, 1.3);
}

TEST(ForestSceneTest, RejectsBadInputsNamingTheKey) {
  config::SceneOptions o;
  const Terrain terrain(o, 1);
  o.placement = "hexagonal";
  try {
    GenerateForest(o, terrain, {}, 0.0, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("placement"));
  }
  try {
    GenerateForest(config::SceneOptions(), terrain, {}, -2.0, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("keep_out_radius_m"));
  }
}

TEST(ForestSceneTest, HectarePlotTiming) {
  config::SceneOptions o;
  o.plot_size_x_m = 100;
  o.plot_size_y_m = 100;
  o.density_stems_per_ha = 400;
  const Terrain terrain(o, 8);
  const auto start = Clock::now();
  const ForestScene s = GenerateForest(o, terrain, {}, 0.0, 8);
  const double seconds = Seconds(start);
  const size_t trees = InventoryTrees(s).size();
  std::printf(
      "[ scene    ] 100 x 100 m, 400 stems/ha: %zu trees, %zu triangles, %zu spheres, "
      "%zu primitives, %.2f s\n",
      trees, s.geometry.triangles.size(), s.geometry.spheres.size(), s.geometry.NumPrimitives(), seconds);
  EXPECT_EQ(trees, 400u);
}

}  // namespace
}  // namespace forestinv::sim
