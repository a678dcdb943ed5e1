#include "forestinv/sim/branches.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "forestinv/sim/stem_mesh.hpp"
#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
constexpr double kLeaderStepM = 0.25;
constexpr double kMinRadiusM = 0.004;
constexpr int kBranchSegments = 6;
constexpr int kBranchSides = 8;

// A tapering circular tube through `centres`, tagged by thickness, closed by
// a cone at its tip.
void AppendTaperedTube(const std::vector<Eigen::Vector3d>& centres, const std::vector<double>& radii,
                       int sides, const Eigen::Vector3d& tip, uint32_t trunk_tag, uint32_t twig_tag,
                       SceneGeometry* geometry) {
  if (centres.size() < 2) return;
  Tube tube;
  tube.rings = CircularRings(centres, radii, sides);
  for (size_t i = 0; i + 1 < centres.size(); ++i) {
    tube.segment_tags.push_back(radii[i + 1] >= kTrunkMinRadiusM ? trunk_tag : twig_tag);
  }
  tube.cap_top = true;
  tube.top_apex = tip;
  tube.top_tag = radii.back() >= kTrunkMinRadiusM ? trunk_tag : twig_tag;
  AppendTube(tube, geometry);
}

}  // namespace

void AppendForkLeaders(const StemAxis& axis, const StemSurface& surface, double fork_arc_m, double stem_top_m,
                       int stem_sides, uint32_t trunk_tag, uint32_t twig_tag, SceneRng* rng,
                       SceneGeometry* geometry) {
  const double t_fork = axis.ParamAtArcLength(fork_arc_m);
  const Eigen::Vector3d tangent = axis.TangentAt(t_fork);
  const double r_fork = surface.NominalRadiusAt(fork_arc_m);
  const double azimuth = rng->Uniform(0, 2 * kPi);
  Eigen::Vector3d side(std::cos(azimuth), std::sin(azimuth), 0);
  side = (side - side.dot(tangent) * tangent).normalized();
  const Eigen::Vector3d hinge = tangent.cross(side).normalized();
  // Starting inside the stem hides the joint, as the real union of wood is.
  const Eigen::Vector3d start = axis.PointAt(t_fork) - 1.5 * r_fork * tangent;
  const double p = surface.Shape().taper_exponent;
  const int sides = std::max(12, stem_sides / 2);
  for (int sign : {1, -1}) {
    const double angle = sign * rng->Uniform(10, 25) * kDeg;
    const Eigen::Vector3d dir = Eigen::AngleAxisd(angle, hinge) * tangent;
    const double top_z = axis.Base().z() + stem_top_m * rng->Uniform(0.88, 1.0);
    const double length = std::max(0.5, (top_z - start.z()) / std::max(dir.z(), 0.3));
    const double r0 = 0.75 * r_fork;
    std::vector<Eigen::Vector3d> centres;
    std::vector<double> radii;
    for (double x = 0; x < length; x += kLeaderStepM) {
      const double r = r0 * std::pow(1.0 - x / length, p);
      if (r < kMinRadiusM) break;
      centres.push_back(start + x * dir);
      radii.push_back(r);
    }
    AppendTaperedTube(centres, radii, sides, start + length * dir, trunk_tag, twig_tag, geometry);
  }
}

void AppendBigBranches(const StemAxis& axis, const StemSurface& surface, const CrownShape& crown,
                       double limit_arc_m, uint32_t trunk_tag, uint32_t twig_tag, SceneRng* rng,
                       SceneGeometry* geometry) {
  const bool birch = crown.species == Species::kBirch;
  const int count = birch ? 3 + static_cast<int>(rng->Index(4)) : 2 + static_cast<int>(rng->Index(3));
  const double crown_base_arc = axis.ArcLengthAt(axis.ParamAtHeight(crown.base_height_m));
  const double stem_arc = surface.Shape().length_m;
  const double azimuth0 = rng->Uniform(0, 2 * kPi);
  for (int j = 0; j < count; ++j) {
    // Draw everything first so a skipped branch does not shift later draws.
    const double s = crown_base_arc + rng->Uniform(0, 0.35) * (stem_arc - crown_base_arc);
    const double radius_share = rng->Uniform(0.35, 0.5);
    const double azimuth = azimuth0 + 2 * kPi * j / count + rng->Uniform(-0.4, 0.4);
    const double elevation = (birch ? rng->Uniform(30, 55) : rng->Uniform(-10, 15)) * kDeg;
    const double reach_share = rng->Uniform(0.6, 0.95);
    if (s > limit_arc_m) continue;
    const double r0 = radius_share * surface.NominalRadiusAt(s);
    if (r0 < kTrunkMinRadiusM) continue;
    const Eigen::Vector3d start = axis.PointAt(axis.ParamAtArcLength(s));
    const Eigen::Vector3d dir(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    const double height = start.z() - axis.Base().z();
    const double length = std::max(0.5, reach_share * crown.RadiusAt(height)) / std::cos(elevation);
    // Birch branches bend up towards the light; conifer branches droop.
    const double bend = birch ? 0.15 : -0.10;
    std::vector<Eigen::Vector3d> centres;
    std::vector<double> radii;
    for (int i = 0; i <= kBranchSegments; ++i) {
      const double f = static_cast<double>(i) / kBranchSegments;
      centres.push_back(start + f * length * dir + bend * length * f * f * Eigen::Vector3d::UnitZ());
      radii.push_back(r0 * (1.0 - 0.65 * f));
    }
    const Eigen::Vector3d tip =
        centres.back() + 2 * radii.back() * (centres.back() - centres[kBranchSegments - 1]).normalized();
    AppendTaperedTube(centres, radii, kBranchSides, tip, trunk_tag, twig_tag, geometry);
  }
}

}  // namespace forestinv::sim
