#include "forestinv/sim/tree_model.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/sim/branches.hpp"
#include "forestinv/sim/stem_axis.hpp"
#include "forestinv/sim/stem_mesh.hpp"
#include "forestinv/sim/stem_section.hpp"
#include "forestinv/sim/stem_surface.hpp"
#include "forestinv/sim/tree_size.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kBreastHeightM = 1.3;

Eigen::Vector3d Horizontal(double azimuth_rad) { return {std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0}; }

Eigen::Vector3d LeanDirection(const TreeParams& p) {
  const double lean = p.lean_deg * kDeg, az = p.lean_azimuth_deg * kDeg;
  return {std::sin(lean) * std::cos(az), std::sin(lean) * std::sin(az), std::cos(lean)};
}

// Highest point of the geometry (vertices and sphere tops).
double TopZ(const SceneGeometry& g) {
  double z = -1e30;
  for (const Eigen::Vector3f& v : g.vertices) z = std::max(z, static_cast<double>(v.z()));
  for (const Eigen::Vector4f& s : g.spheres) z = std::max(z, static_cast<double>(s.z() + s.w()));
  return z;
}

}  // namespace

TreeParams DrawTreeParams(const config::SceneOptions& options, const Eigen::Vector3d& base_m, SceneRng* rng) {
  TreeParams p;
  p.species = ParseSpecies(options.species);
  const bool birch = p.species == Species::kBirch;
  p.base_m = base_m;
  p.dbh_nominal_cm = DrawDbhCm(options, rng);
  p.height_m = DrawHeightM(options, p.dbh_nominal_cm, rng);
  // Birch leaders dissolve into the crown; conifer stems run to the top.
  p.stem_height_fraction = birch ? 0.93 : 0.97;
  p.lean_deg = options.lean_max_deg * rng->Uniform();
  p.lean_azimuth_deg = rng->Uniform(0, 360);
  p.sweep_m = options.sweep_max_m * rng->Uniform();
  p.sweep_azimuth_deg = rng->Uniform(0, 360);
  p.ellipticity = options.ellipticity_max * rng->Uniform();
  p.ellipse_azimuth_deg = rng->Uniform(0, 360);
  p.bark_roughness_mm = options.bark_roughness_mm;
  p.buttress_flare = options.buttress_flare * rng->Uniform(0.7, 1.0);
  // Stem form exponents between a paraboloid (0.5) and a cone (1): birch
  // tapers faster into its crown than a conifer's excurrent stem.
  p.taper_exponent = birch ? rng->Uniform(0.6, 0.75) : rng->Uniform(0.7, 0.85);
  p.forked = rng->Bernoulli(options.fork_fraction);
  p.fork_arc_fraction = rng->Uniform(0.4, 0.7);
  p.crown_base_fraction = std::clamp(options.crown_base_fraction + rng->Uniform(-0.05, 0.05), 0.05, 0.95);
  // Crown width ∝ DBH, roughly as in Nordic crown-width models (Hasenauer
  // 1997 form cw = a + b·d): ~4.5 m for a 25 cm birch, ~3.6 m for a conifer.
  p.crown_radius_m = 0.5 * (birch ? 1.0 + 0.14 * p.dbh_nominal_cm : 0.8 + 0.11 * p.dbh_nominal_cm) *
                     rng->Uniform(0.85, 1.15);
  // NIR albedo: white birch bark is bright, conifer bark dark; leaves reflect
  // strongly in the NIR, needles a little less.
  p.bark_reflectivity = static_cast<float>((birch ? 0.5 : 0.32) * rng->Uniform(0.9, 1.1));
  p.foliage_reflectivity = static_cast<float>((birch ? 0.45 : 0.38) * rng->Uniform(0.9, 1.1));
  p.detail_seed = rng->Bits();
  return p;
}

TreeModel BuildTree(const TreeParams& params, int32_t tree_id) {
  TreeModel model;
  SceneGeometry& g = model.geometry;
  const uint32_t trunk_tag = g.AddTag({SemanticClass::kTrunk, tree_id, params.bark_reflectivity});
  const uint32_t twig_tag = g.AddTag({SemanticClass::kFoliage, tree_id, params.bark_reflectivity});
  const uint32_t leaf_tag = g.AddTag({SemanticClass::kFoliage, tree_id, params.foliage_reflectivity});
  SceneRng rng(params.detail_seed, SceneStream::kTree, 0);

  const Eigen::Vector3d direction = LeanDirection(params);
  const double stem_top_m = params.stem_height_fraction * params.height_m;
  const StemAxis axis(params.base_m, direction, stem_top_m / direction.z(), params.sweep_m,
                      Horizontal(params.sweep_azimuth_deg * kDeg));
  StemShape shape;
  shape.r_bh_m = params.dbh_nominal_cm / 200.0;
  shape.length_m = axis.ArcLength();
  shape.taper_exponent = params.taper_exponent;
  shape.buttress_flare = params.buttress_flare;
  shape.ellipticity = params.ellipticity;
  shape.bark_roughness_m = params.bark_roughness_mm / 1000.0;
  shape.bark_seed = rng.Bits();
  shape.ring_sides = StemSides(shape.r_bh_m);
  const StemSurface surface(shape);

  StemMeshSpec spec;
  spec.embed_m = params.ground_embed_m;
  spec.major_azimuth_rad = params.ellipse_azimuth_deg * kDeg;
  spec.trunk_tag = trunk_tag;
  spec.twig_tag = twig_tag;
  const double fork_arc = params.fork_arc_fraction * shape.length_m;
  if (params.forked) {
    // The main stem ends just above the fork inside the two leaders.
    const double r_fork = surface.NominalRadiusAt(fork_arc);
    spec.stop_arc_m = fork_arc + r_fork;
    spec.apex_arc_m = fork_arc + 2.5 * r_fork;
  }
  const StemMeshRange stem = AppendStemMesh(axis, surface, spec, &g);
  model.stem_sides = stem.sides;
  model.stem_rings = stem.rings;

  const double crown_base_m = params.crown_base_fraction * params.height_m;
  if (params.forked) {
    AppendForkLeaders(axis, surface, fork_arc, stem_top_m, stem.sides, trunk_tag, twig_tag, &rng, &g);
  }
  CrownShape crown{params.species, crown_base_m, params.height_m, params.crown_radius_m};
  if (params.with_branches) {
    const double branch_limit_arc = params.forked ? fork_arc - 0.3 : 0.9 * shape.length_m;
    AppendBigBranches(axis, surface, crown, branch_limit_arc, trunk_tag, twig_tag, &rng, &g);
  }
  if (params.with_crown) AppendCrown(crown, axis, leaf_tag, rng.Bits(), &g);

  // Truth from the mesh: cut at 1.3 m of arc length, perpendicular to the axis.
  TreeTruth& truth = model.truth;
  truth.tree_id = tree_id;
  truth.x_m = params.base_m.x();
  truth.y_m = params.base_m.y();
  truth.z_base_m = params.base_m.z();
  truth.lean_deg = params.lean_deg;
  truth.forked = params.forked;
  const double t_bh = axis.ParamAtArcLength(kBreastHeightM);
  const Eigen::Vector3d bh_point = axis.PointAt(t_bh);
  const SectionMeasure section = MeasureSection(g, stem.first_triangle, stem.end_triangle, bh_point,
                                                axis.TangentAt(t_bh), 4 * shape.r_bh_m + 0.1);
  if (section.valid) {
    truth.dbh_cm = section.girth_m / kPi * 100.0;
    truth.breast_height_centre_m = section.centroid_m;
  } else {
    truth.dbh_cm = params.dbh_nominal_cm;  // not reached for stems taller than 1.3 m
    truth.breast_height_centre_m = bh_point;
  }
  truth.height_m = TopZ(g) - params.base_m.z();
  return model;
}

}  // namespace forestinv::sim
