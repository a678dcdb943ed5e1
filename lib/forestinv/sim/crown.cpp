#include "forestinv/sim/crown.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Clumps per m³ of envelope: ~3500 for a 25 cm birch (crown ~120 m³), which
// makes the crown nearly opaque from the side with a few gaps, as in leaf-on
// scans; clamped so tiny and huge crowns stay sensible.
constexpr double kClumpsPerM3 = 28.0;
constexpr int kMinClumps = 150;
constexpr int kMaxClumps = 8000;
constexpr int kClumpsPerTwig = 25;
constexpr double kTwigSphereStepM = 0.06;

// Relative height within the crown, 0 at the base, 1 at the top.
double Relative(const CrownShape& c, double height_m) {
  return (height_m - c.base_height_m) / (c.top_height_m - c.base_height_m);
}

// A point at height h, horizontal offset (radius q·ρ, azimuth a) from the axis.
Eigen::Vector3d AroundAxis(const StemAxis& axis, double height_m, double radius_m, double azimuth) {
  const Eigen::Vector3d centre = axis.PointAt(axis.ParamAtHeight(height_m));
  return centre + radius_m * Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0);
}

// Height drawn with density ∝ ρ(h)² (i.e. uniform over the crown volume).
double DrawHeight(const CrownShape& c, SceneRng* rng) {
  for (int i = 0; i < 1000; ++i) {
    const double h = rng->Uniform(c.base_height_m, c.top_height_m);
    const double f = c.RadiusAt(h) / c.radius_m;
    if (rng->Uniform() < f * f) return h;
  }
  return 0.5 * (c.base_height_m + c.top_height_m);
}

}  // namespace

Species ParseSpecies(const std::string& name) {
  if (name == "birch") return Species::kBirch;
  if (name == "conifer") return Species::kConifer;
  throw Error("species: must be birch or conifer (got \"" + name + "\")");
}

double CrownShape::RadiusAt(double height_m) const {
  const double u = Relative(*this, height_m);
  if (!(u >= 0 && u <= 1)) return 0.0;
  if (species == Species::kBirch) {
    // An ellipse profile in a warped height (u^0.8) puts the widest point at
    // ~42 % of the crown length, like a birch's ovoid crown.
    const double w = std::pow(u, 0.8);
    return radius_m * std::sqrt(std::max(0.0, 4 * w * (1 - w)));
  }
  // Cone, with the lowest whorls a little shorter than the widest ones.
  // (1 − u)·(0.6 + 0.4·min(1, u/0.1)) peaks at 0.9 (u = 0.1): scale to radius_m.
  return radius_m * (1 - u) * (0.6 + 0.4 * std::min(1.0, u / 0.1)) / 0.9;
}

double CrownShape::VolumeM3() const {
  constexpr int kSlices = 100;
  const double dh = (top_height_m - base_height_m) / kSlices;
  double v = 0;
  for (int i = 0; i < kSlices; ++i) {
    const double r = RadiusAt(base_height_m + (i + 0.5) * dh);
    v += kPi * r * r * dh;
  }
  return v;
}

CrownStats AppendCrown(const CrownShape& crown, const StemAxis& axis, uint32_t tag, uint64_t seed,
                       SceneGeometry* geometry) {
  CrownStats stats;
  if (!(crown.top_height_m > crown.base_height_m) || !(crown.radius_m > 0)) return stats;
  SceneRng rng(seed, SceneStream::kTree, 0xc40f);
  const bool birch = crown.species == Species::kBirch;
  stats.clumps =
      std::clamp(static_cast<int>(std::lround(kClumpsPerM3 * crown.VolumeM3())), kMinClumps, kMaxClumps);
  for (int i = 0; i < stats.clumps; ++i) {
    const double h = DrawHeight(crown, &rng);
    // Area-uniform in the annulus 0.5ρ..ρ: the crown interior is mostly
    // shaded branches, the foliage is in the outer shell.
    const double q = std::sqrt(rng.Uniform(0.25, 1.0));
    const double r =
        birch ? 0.03 + 0.09 * std::pow(rng.Uniform(), 2.0) : 0.03 + 0.07 * std::pow(rng.Uniform(), 2.0);
    Eigen::Vector3d c = AroundAxis(axis, h, q * crown.RadiusAt(h), rng.Uniform(0, 2 * kPi));
    // Keep the crown top at top_height_m.
    c.z() = std::min(c.z(), axis.Base().z() + crown.top_height_m - r);
    geometry->AddSphere(c.cast<float>(), static_cast<float>(r), tag);
  }
  // Twigs: birch twigs rise towards the light, conifer shoots are level or
  // hang a little.
  const int twigs = stats.clumps / kClumpsPerTwig;
  for (int i = 0; i < twigs; ++i) {
    const double h = DrawHeight(crown, &rng);
    const double azimuth = rng.Uniform(0, 2 * kPi);
    const double elevation = (birch ? rng.Uniform(10, 50) : rng.Uniform(-20, 5)) * kPi / 180;
    const Eigen::Vector3d start = AroundAxis(axis, h, 0.0, 0.0);
    const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    const double reach = crown.RadiusAt(h) * rng.Uniform(0.7, 1.0) / std::cos(elevation);
    for (double l = 0.3 * reach; l <= reach; l += kTwigSphereStepM) {
      const Eigen::Vector3d p = start + l * dir;
      const double hp = p.z() - axis.Base().z();
      const Eigen::Vector3d on_axis = AroundAxis(axis, hp, 0.0, 0.0);
      const double off = std::hypot(p.x() - on_axis.x(), p.y() - on_axis.y());
      if (off > crown.RadiusAt(hp)) break;  // left the envelope
      geometry->AddSphere(p.cast<float>(), static_cast<float>(rng.Uniform(0.008, 0.018)), tag);
      ++stats.twig_spheres;
    }
  }
  return stats;
}

}  // namespace forestinv::sim
