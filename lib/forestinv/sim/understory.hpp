#pragma once
// Understory and ground clutter: shrubs, saplings and grass (this file) and
// fallen logs and rocks (ground_debris.hpp), at the densities in SceneOptions,
// inside the plot, standing on the terrain.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/ground_truth.hpp"
#include "forestinv/sim/keep_out.hpp"
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/terrain.hpp"

namespace forestinv::sim {

struct StemFootprint {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  double radius_m = 0;  // widest radius near the ground
};

// What every clutter generator needs to know about the rest of the scene.
struct UnderstoryContext {
  const config::SceneOptions* options = nullptr;
  const Terrain* terrain = nullptr;
  const KeepOutCorridor* corridor = nullptr;
  std::vector<StemFootprint> stems;  // placed trees, kept clear of logs, rocks and saplings
  uint64_t seed = 0;

  // True when a disc (or a capsule a–b) of radius r comes within gap_m of a stem.
  bool HitsStem(const Eigen::Vector2d& xy, double radius_m, double gap_m) const;
  bool HitsStem(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_m, double gap_m) const;
  // Half sizes of the plot (m); clutter is placed in [-half, half].
  Eigen::Vector2d PlotHalfSize() const;
};

// Shrubs: ellipsoidal clusters of 2–6 cm foliage spheres, 0.4–1.8 m tall,
// class foliage, tree_id −1; kept out of the corridor.
void AppendShrubs(const UnderstoryContext& context, SceneGeometry* geometry);

// Saplings: thin stems (DBH 1–5 cm, 2–5 m tall, 8-sided tube) with a small
// crown. By the project's convention (core/semantic_class.hpp) saplings are
// understory, so every primitive is class foliage with tree_id −1. Their truth
// is returned (sapling = true, tree_id = −1, DBH measured from the mesh like a
// tree's) so evaluation can tell a detected sapling from a false tree.
std::vector<TreeTruth> AppendSaplings(const UnderstoryContext& context, SceneGeometry* geometry);

// Grass tufts: three thin leaning triangles each, 5–30 cm tall. Tufts under
// 10 cm are class ground, taller ones foliage (the class definitions draw the
// line there); tree_id −1. Not kept out of the corridor (it is driven over).
void AppendGrass(const UnderstoryContext& context, SceneGeometry* geometry);

}  // namespace forestinv::sim
