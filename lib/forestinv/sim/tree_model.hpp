#pragma once
// One tree: its random form (TreeParams, drawn once from the scene options)
// and its geometry (stem, fork leaders, big branches, crown), with the ground
// truth measured from that geometry.
#include <Eigen/Core>
#include <cstdint>

#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/crown.hpp"
#include "forestinv/sim/ground_truth.hpp"
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {

struct TreeParams {
  Species species = Species::kBirch;
  Eigen::Vector3d base_m = Eigen::Vector3d::Zero();  // stem axis at the ground (terrain height)
  double dbh_nominal_cm = 25;                        // drawn diameter; the truth is measured from the mesh
  double height_m = 18;                              // crown top above base_m
  double stem_height_fraction = 0.95;                // stem apex height / height_m
  double lean_deg = 0;
  double lean_azimuth_deg = 0;  // direction the stem leans towards (deg from +x)
  double sweep_m = 0;           // lateral bow at mid-length
  double sweep_azimuth_deg = 0;
  double ellipticity = 0;          // 1 − minor/major of the section
  double ellipse_azimuth_deg = 0;  // horizontal direction of the major axis
  double bark_roughness_mm = 0;
  double buttress_flare = 0;
  double taper_exponent = 0.7;
  bool forked = false;
  double fork_arc_fraction = 0.55;  // fork position / stem arc length
  double crown_base_fraction = 0.45;
  double crown_radius_m = 2;
  // The stem mesh continues this far below base_m (m of arc length) so no
  // gap opens where the terrain around the stem is lower than at the axis.
  double ground_embed_m = 0.3;
  float bark_reflectivity = 0.45f;
  float foliage_reflectivity = 0.45f;
  uint64_t detail_seed = 0;  // bark relief, fork, branches and foliage layout
  bool with_branches = true;
  bool with_crown = true;
};

// Draws a tree standing at base_m (z = terrain height) from the scene options:
// DBH and height (tree_size.hpp), lean, sweep, ellipticity, flare, fork,
// crown size and reflectivities.
TreeParams DrawTreeParams(const config::SceneOptions& options, const Eigen::Vector3d& base_m, SceneRng* rng);

struct TreeModel {
  SceneGeometry geometry;
  TreeTruth truth;
  int stem_sides = 0;  // ring points of the main stem
  int stem_rings = 0;
};

// Builds the tree's geometry; every primitive is tagged with tree_id (trunk
// for stem and branch parts ≥ 5 cm thick, foliage for thinner parts and the
// crown). truth.dbh_cm is the girth of the convex hull of the mesh's cut at
// 1.3 m of arc length along the axis, perpendicular to it, divided by π;
// truth.breast_height_centre_m is that cut's centroid; truth.height_m the
// highest point of the tree's geometry above base_m.
TreeModel BuildTree(const TreeParams& params, int32_t tree_id);

}  // namespace forestinv::sim
