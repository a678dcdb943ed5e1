#include "forestinv/sim/understory.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/sim/crown.hpp"
#include "forestinv/sim/scene_random.hpp"
#include "forestinv/sim/stem_axis.hpp"
#include "forestinv/sim/stem_section.hpp"
#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr int kPlacementTries = 20;
constexpr int kGrassChunk = 256;       // tufts per random engine (engine seeding is not free)
constexpr double kShortGrassM = 0.10;  // below this grass counts as ground

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len_sq = ab.squaredNorm();
  const double t = len_sq > 0 ? std::clamp((p - a).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double PlotAreaM2(const UnderstoryContext& c) { return c.options->plot_size_x_m * c.options->plot_size_y_m; }

Eigen::Vector2d UniformInPlot(const UnderstoryContext& c, SceneRng* rng) {
  const Eigen::Vector2d h = c.PlotHalfSize();
  return {rng->Uniform(-h.x(), h.x()), rng->Uniform(-h.y(), h.y())};
}

// One sapling at xy: returns false when nothing was built.
bool BuildSapling(const UnderstoryContext& c, const Eigen::Vector2d& xy, SceneRng* rng, uint32_t stem_tag,
                  uint32_t leaf_tag, SceneGeometry* g, TreeTruth* truth) {
  const double dbh_cm = rng->Uniform(1.0, 5.0);
  const double height = std::clamp(2.0 + 0.75 * (dbh_cm - 1.0) + rng->Uniform(-0.5, 0.5), 2.0, 5.0);
  const double lean = rng->Uniform(0, 8) * kDeg, lean_az = rng->Uniform(0, 2 * kPi);
  const Eigen::Vector3d base(xy.x(), xy.y(), c.terrain->HeightAt(xy.x(), xy.y()));
  const Eigen::Vector3d dir(std::sin(lean) * std::cos(lean_az), std::sin(lean) * std::sin(lean_az),
                            std::cos(lean));
  const double length = 0.97 * height / dir.z();
  const StemAxis axis(base, dir, length, 0.0, Eigen::Vector3d::UnitX());
  const double r_bh = dbh_cm / 200;
  // Rings at fixed arc lengths including 1.3 m; radius tapers as (L − s)^0.7.
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> radii;
  for (double s : {-0.15, 0.0, 0.4, 0.9, 1.3}) {
    centres.push_back(axis.PointAt(s));
    radii.push_back(r_bh * (1.0 + 0.08 * (1.3 - s) / 1.3));
  }
  for (double s = 1.8; s < length - 0.25; s += 0.5) {
    centres.push_back(axis.PointAt(s));
    radii.push_back(r_bh * std::pow((length - s) / (length - 1.3), 0.7));
  }
  Tube tube;
  tube.rings = CircularRings(centres, radii, 8);
  tube.segment_tags.assign(centres.size() - 1, stem_tag);
  tube.cap_top = true;
  tube.top_apex = axis.PointAt(length);
  tube.top_tag = stem_tag;
  tube.cap_bottom = true;
  tube.bottom_apex = axis.PointAt(-0.2);
  tube.bottom_tag = stem_tag;
  const size_t first = AppendTube(tube, g);
  const size_t end = g->triangles.size();
  const Species species = ParseSpecies(c.options->species);
  const CrownShape crown{species, rng->Uniform(0.35, 0.55) * height, height, rng->Uniform(0.25, 0.6)};
  AppendCrown(crown, axis, leaf_tag, rng->Bits(), g);

  const SectionMeasure section = MeasureSection(*g, first, end, axis.PointAt(1.3), axis.TangentAt(1.3), 0.2);
  truth->tree_id = -1;
  truth->sapling = true;
  truth->x_m = xy.x();
  truth->y_m = xy.y();
  truth->z_base_m = base.z();
  truth->dbh_cm = section.valid ? section.girth_m / kPi * 100 : dbh_cm;
  truth->breast_height_centre_m = section.valid ? section.centroid_m : axis.PointAt(1.3);
  truth->height_m = height;
  truth->lean_deg = lean / kDeg;
  return true;
}

}  // namespace

bool UnderstoryContext::HitsStem(const Eigen::Vector2d& xy, double radius_m, double gap_m) const {
  return HitsStem(xy, xy, radius_m, gap_m);
}

bool UnderstoryContext::HitsStem(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_m,
                                 double gap_m) const {
  for (const StemFootprint& s : stems) {
    if (PointSegmentDistance(s.xy_m, a, b) < s.radius_m + radius_m + gap_m) return true;
  }
  return false;
}

Eigen::Vector2d UnderstoryContext::PlotHalfSize() const {
  return {options->plot_size_x_m / 2, options->plot_size_y_m / 2};
}

void AppendShrubs(const UnderstoryContext& c, SceneGeometry* g) {
  SceneRng layout(c.seed, SceneStream::kUnderstoryLayout, static_cast<uint64_t>(SceneStream::kShrub));
  const int64_t count = layout.Count(c.options->shrubs_per_100m2 * PlotAreaM2(c) / 100);
  const uint32_t tag = g->AddTag({SemanticClass::kFoliage, -1, 0.42f});
  for (int64_t i = 0; i < count; ++i) {
    SceneRng rng(c.seed, SceneStream::kShrub, static_cast<uint64_t>(i));
    const double height = rng.Uniform(0.4, 1.8);
    const double half_width = 0.15 + rng.Uniform(0.25, 0.5) * height;
    Eigen::Vector2d xy;
    bool ok = false;
    for (int k = 0; k < kPlacementTries && !ok; ++k) {
      xy = UniformInPlot(c, &rng);
      ok = !c.corridor->Blocks(xy, half_width);
    }
    if (!ok) continue;
    const double volume = 4.0 / 3.0 * kPi * half_width * half_width * height / 2;
    const int spheres = std::clamp(static_cast<int>(std::lround(60 * volume)), 20, 400);
    for (int k = 0; k < spheres; ++k) {
      // Outer shell of the ellipsoid (radius fraction ≥ 0.6), where leaves are.
      Eigen::Vector3d u;
      do {
        // One draw per statement: the order of a call's arguments is
        // unspecified (g++ and clang++ differ), and so would the scene be.
        // Drawn last-first, as g++ evaluated them, which keeps its scenes.
        const double uz = rng.Uniform(-1, 1), uy = rng.Uniform(-1, 1), ux = rng.Uniform(-1, 1);
        u = Eigen::Vector3d(ux, uy, uz);
      } while (u.squaredNorm() > 1.0 || u.squaredNorm() < 0.36);
      const double x = xy.x() + half_width * u.x(), y = xy.y() + half_width * u.y();
      // The shrub follows the ground under it, so it sits on slopes.
      const double z = c.terrain->HeightAt(x, y) + 0.5 * height * (1 + u.z());
      g->AddSphere(Eigen::Vector3f(x, y, z), static_cast<float>(rng.Uniform(0.02, 0.06)), tag);
    }
  }
}

std::vector<TreeTruth> AppendSaplings(const UnderstoryContext& c, SceneGeometry* g) {
  std::vector<TreeTruth> truths;
  SceneRng layout(c.seed, SceneStream::kUnderstoryLayout, static_cast<uint64_t>(SceneStream::kSapling));
  const int64_t count = layout.Count(c.options->saplings_per_100m2 * PlotAreaM2(c) / 100);
  const uint32_t stem_tag = g->AddTag({SemanticClass::kFoliage, -1, 0.4f});
  const uint32_t leaf_tag = g->AddTag({SemanticClass::kFoliage, -1, 0.45f});
  for (int64_t i = 0; i < count; ++i) {
    SceneRng rng(c.seed, SceneStream::kSapling, static_cast<uint64_t>(i));
    Eigen::Vector2d xy;
    bool ok = false;
    for (int k = 0; k < kPlacementTries && !ok; ++k) {
      xy = UniformInPlot(c, &rng);
      // A lean of ≤ 8° moves a 5 m stem ≤ 0.7 m: keep that clear of the path.
      ok = !c.corridor->Blocks(xy, 0.7) && !c.HitsStem(xy, 0.03, 0.5);
    }
    if (!ok) continue;
    TreeTruth truth;
    if (BuildSapling(c, xy, &rng, stem_tag, leaf_tag, g, &truth)) truths.push_back(truth);
  }
  return truths;
}

void AppendGrass(const UnderstoryContext& c, SceneGeometry* g) {
  SceneRng layout(c.seed, SceneStream::kUnderstoryLayout, static_cast<uint64_t>(SceneStream::kGrass));
  const int64_t count = layout.Count(c.options->grass_blades_per_m2 * PlotAreaM2(c));
  const uint32_t tall_tag = g->AddTag({SemanticClass::kFoliage, -1, 0.35f});
  const uint32_t short_tag = g->AddTag({SemanticClass::kGround, -1, 0.3f});
  g->vertices.reserve(g->vertices.size() + 9 * static_cast<size_t>(count));
  for (int64_t chunk = 0; chunk * kGrassChunk < count; ++chunk) {
    SceneRng rng(c.seed, SceneStream::kGrass, static_cast<uint64_t>(chunk));
    const int64_t end = std::min<int64_t>(count, (chunk + 1) * kGrassChunk);
    for (int64_t i = chunk * kGrassChunk; i < end; ++i) {
      const Eigen::Vector2d xy = UniformInPlot(c, &rng);
      const double tuft_height = 0.05 + 0.25 * std::pow(rng.Uniform(), 1.5);
      const uint32_t tag = tuft_height < kShortGrassM ? short_tag : tall_tag;
      // Rooted 1 cm below the surface so no gap shows at the base.
      const double z0 = c.terrain->HeightAt(xy.x(), xy.y()) - 0.01;
      const double azimuth0 = rng.Uniform(0, 2 * kPi);
      for (int b = 0; b < 3; ++b) {
        const double az = azimuth0 + 2 * kPi * b / 3 + rng.Uniform(-0.5, 0.5);
        const double lean = rng.Uniform(10, 35) * kDeg;
        const double h = tuft_height * rng.Uniform(0.7, 1.0);
        const double half_width = rng.Uniform(0.002, 0.004);
        const Eigen::Vector2d out(std::cos(az), std::sin(az));
        const Eigen::Vector2d across(-out.y(), out.x());
        const Eigen::Vector2d tip_xy = xy + h * std::sin(lean) * out;
        const Eigen::Vector2d left = xy + half_width * across, right = xy - half_width * across;
        g->AddTriangle(Eigen::Vector3f(left.x(), left.y(), z0), Eigen::Vector3f(right.x(), right.y(), z0),
                       Eigen::Vector3f(tip_xy.x(), tip_xy.y(), z0 + 0.01 + h * std::cos(lean)), tag);
      }
    }
  }
}

}  // namespace forestinv::sim
