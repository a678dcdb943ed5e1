#include "forestinv/sim/forest_scene.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/ground_debris.hpp"
#include "forestinv/sim/keep_out.hpp"
#include "forestinv/sim/placement.hpp"
#include "forestinv/sim/scene_random.hpp"
#include "forestinv/sim/tree_model.hpp"
#include "forestinv/sim/tree_size.hpp"
#include "forestinv/sim/understory.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
// The platform (and an operator carrying it) is up to ~2 m tall: the corridor
// must be clear of stems up to this height, leaning ones included.
constexpr double kPlatformHeightM = 2.0;

// Widest stem radius near the ground for a drawn tree (flare, taper gain,
// ellipse, relief); mirrors StemSurface with margin.
double BaseRadiusM(const TreeParams& p) {
  return p.dbh_nominal_cm / 200 * 1.11 * (1 + p.buttress_flare) / std::sqrt(1 - p.ellipticity) +
         p.bark_roughness_mm / 1000;
}

// How far below the ground point the stem mesh must reach so the lowest ring
// is under the terrain all around the stem.
double GroundEmbedM(const Terrain& terrain, const TreeParams& p) {
  const double r = 1.2 * BaseRadiusM(p) + 0.02;
  double lowest = p.base_m.z();
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * kPi * k / 16;
    lowest =
        std::min(lowest, terrain.HeightAt(p.base_m.x() + r * std::cos(a), p.base_m.y() + r * std::sin(a)));
  }
  // A leaning ring is tilted by the lean: its low side drops by r·sin(lean).
  return (p.base_m.z() - lowest) + r * std::sin(p.lean_deg * kDeg) + 0.1;
}

// Horizontal position of a leaning stem's axis at height h (sweep ignored;
// it is covered by the margin in StemsCollide).
Eigen::Vector2d AxisXyAt(const TreeParams& p, double h) {
  const double off = h * std::tan(p.lean_deg * kDeg), az = p.lean_azimuth_deg * kDeg;
  return p.base_m.head<2>() + off * Eigen::Vector2d(std::cos(az), std::sin(az));
}

// True when two leaning stems would intersect below the lower crown base
// (where a stem is a clean cylinder-like shape; crowns may interlock).
bool StemsCollide(const TreeParams& a, const TreeParams& b) {
  const double top = std::min(a.crown_base_fraction * a.height_m, b.crown_base_fraction * b.height_m);
  const double margin = a.sweep_m + b.sweep_m + 0.03;
  for (double h = 0; h <= top; h += 0.25) {
    if ((AxisXyAt(a, h) - AxisXyAt(b, h)).norm() < BaseRadiusM(a) + BaseRadiusM(b) + margin) {
      return true;
    }
  }
  return false;
}

// Serially, in id order: a tree whose stem would grow into an earlier one
// leans straight away from it instead (the stronger neighbour shaded it).
void ResolveStemCollisions(std::vector<TreeParams>* trees) {
  const double reach = 30.0 * std::tan(30 * kDeg) + 2.0;
  for (size_t j = 0; j < trees->size(); ++j) {
    TreeParams& b = (*trees)[j];
    for (size_t i = 0; i < j; ++i) {
      const TreeParams& a = (*trees)[i];
      const Eigen::Vector2d d = b.base_m.head<2>() - a.base_m.head<2>();
      if (d.norm() > reach || !StemsCollide(a, b)) continue;
      b.lean_azimuth_deg = std::atan2(d.y(), d.x()) / kDeg;
      if (StemsCollide(a, b)) b.lean_deg = 0;
    }
  }
}

}  // namespace

ForestScene GenerateForest(const config::SceneOptions& options, const Terrain& terrain,
                           const std::vector<Eigen::Vector2d>& keep_out_path_xy_m, double keep_out_radius_m,
                           uint64_t seed) {
  std::string why;
  if (!options.Check(&why)) throw Error("scene." + why);
  const KeepOutCorridor corridor(keep_out_path_xy_m, keep_out_radius_m);
  ForestScene scene;
  terrain.AppendMesh(&scene.geometry);

  std::vector<Eigen::Vector2d> sites =
      PlaceStems(options, corridor, MaxStemReachM(options, kPlatformHeightM), seed);
  std::sort(sites.begin(), sites.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<TreeParams> params;
  params.reserve(sites.size());
  for (size_t i = 0; i < sites.size(); ++i) {
    SceneRng rng(seed, SceneStream::kTree, i + 1);
    const Eigen::Vector3d base(sites[i].x(), sites[i].y(), terrain.HeightAt(sites[i].x(), sites[i].y()));
    params.push_back(DrawTreeParams(options, base, &rng));
    params.back().ground_embed_m = GroundEmbedM(terrain, params.back());
  }
  ResolveStemCollisions(&params);

  std::vector<TreeModel> models(params.size());
  tbb::parallel_for(size_t{0}, params.size(),
                    [&](size_t i) { models[i] = BuildTree(params[i], static_cast<int32_t>(i + 1)); });
  for (TreeModel& m : models) {
    scene.geometry.Append(m.geometry);
    scene.trees.push_back(m.truth);
    m.geometry = SceneGeometry();  // release memory as we go
  }

  UnderstoryContext context;
  context.options = &options;
  context.terrain = &terrain;
  context.corridor = &corridor;
  context.seed = seed;
  for (const TreeParams& p : params) context.stems.push_back({p.base_m.head<2>(), BaseRadiusM(p)});
  AppendShrubs(context, &scene.geometry);
  std::vector<TreeTruth> saplings = AppendSaplings(context, &scene.geometry);
  scene.trees.insert(scene.trees.end(), saplings.begin(), saplings.end());
  AppendGrass(context, &scene.geometry);
  AppendLogs(context, &scene.geometry);
  AppendRocks(context, &scene.geometry);
  return scene;
}

}  // namespace forestinv::sim
