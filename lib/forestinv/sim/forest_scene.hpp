#pragma once
// A complete synthetic forest plot: terrain mesh, trees (stems, forks,
// branches, crowns), understory and ground clutter, with the truth about
// every tree.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/ground_truth.hpp"
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/terrain.hpp"

namespace forestinv::sim {

struct ForestScene {
  SceneGeometry geometry;  // terrain mesh included
  // Inventory trees first, tree_id 1..N, then saplings (sapling = true,
  // tree_id −1: their geometry is understory foliage, see understory.hpp).
  std::vector<TreeTruth> trees;
};

// Generates the plot described by `options` on `terrain`. No stem, sapling,
// shrub, log or rock is placed where it would reach within keep_out_radius_m
// of the polyline keep_out_path_xy_m (the platform path; empty for none).
//
// Tree ids are 1..N in order of increasing x, then y, of the stem's ground
// point, so an id names the same tree in every product of one scene.
// Deterministic: each object draws from its own engine seeded from
// (seed, kind, index), and trees are built in parallel but appended in id
// order, so equal inputs give identical geometry with any thread count.
// Throws Error naming the key for invalid options or a negative radius.
ForestScene GenerateForest(const config::SceneOptions& options, const Terrain& terrain,
                           const std::vector<Eigen::Vector2d>& keep_out_path_xy_m, double keep_out_radius_m,
                           uint64_t seed);

}  // namespace forestinv::sim
