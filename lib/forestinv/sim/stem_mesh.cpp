#include "forestinv/sim/stem_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBreastHeightM = 1.3;
constexpr double kMaxSagM = 0.001;
// Rings stop where the stem is thinner than this; the cone to the apex closes it.
constexpr double kMinRingRadiusM = 0.004;

std::vector<double> RingStations(const StemSurface& surface, const StemMeshSpec& spec, double stop_arc_m) {
  std::vector<double> s;
  // Fine grid anchored at breast height, from below the ground to 3 m.
  const int k_lo = static_cast<int>(std::floor((-spec.embed_m - kBreastHeightM) / kFineRingStepM));
  for (int k = k_lo;; ++k) {
    const double sk = kBreastHeightM + k * kFineRingStepM;
    if (sk > kFineRingTopM + 1e-9 || sk > stop_arc_m) break;
    s.push_back(sk);
  }
  if (s.empty()) s.push_back(std::min(-spec.embed_m, stop_arc_m));
  for (double sk = s.back() + kCoarseRingStepM; sk <= stop_arc_m + 1e-9; sk += kCoarseRingStepM) {
    if (surface.NominalRadiusAt(sk) < kMinRingRadiusM) break;
    s.push_back(sk);
  }
  return s;
}

}  // namespace

int StemSides(double r_bh_m) {
  if (!(r_bh_m > kMaxSagM)) return 24;
  const int n = static_cast<int>(std::ceil(kPi / std::acos(1.0 - kMaxSagM / r_bh_m)));
  return std::clamp(n, 24, 40);
}

StemMeshRange AppendStemMesh(const StemAxis& axis, const StemSurface& surface, const StemMeshSpec& spec,
                             SceneGeometry* geometry) {
  const double length = surface.Shape().length_m;
  const double stop = spec.stop_arc_m > 0 ? std::min(spec.stop_arc_m, length) : length;
  const double apex_arc = spec.apex_arc_m > 0 ? spec.apex_arc_m : length;
  const int n = StemSides(surface.Shape().r_bh_m);
  const double girth_scale = PolygonGirthScale(n);
  const Eigen::Vector3d major(std::cos(spec.major_azimuth_rad), std::sin(spec.major_azimuth_rad), 0);

  Tube tube;
  const std::vector<double> stations = RingStations(surface, spec, stop);
  for (double s : stations) {
    const double t = axis.ParamAtArcLength(s);
    const Eigen::Vector3d centre = axis.PointAt(t);
    const Eigen::Vector3d tangent = axis.TangentAt(t);
    // The section's frame: the (horizontal) major-axis direction projected
    // into the ring plane; lean ≤ 30° keeps it well defined and untwisted.
    const Eigen::Vector3d nx = (major - major.dot(tangent) * tangent).normalized();
    const Eigen::Vector3d ny = tangent.cross(nx);
    Ring ring(n);
    for (int k = 0; k < n; ++k) {
      const double th = 2 * kPi * k / n;
      const double r = girth_scale * surface.RadiusAt(s, th);
      ring[k] = centre + r * (std::cos(th) * nx + std::sin(th) * ny);
    }
    tube.rings.push_back(std::move(ring));
  }
  for (size_t i = 0; i + 1 < stations.size(); ++i) {
    const bool thick = surface.NominalRadiusAt(stations[i + 1]) >= kTrunkMinRadiusM;
    tube.segment_tags.push_back(thick ? spec.trunk_tag : spec.twig_tag);
  }
  tube.cap_bottom = true;
  tube.bottom_apex = axis.PointAt(axis.ParamAtArcLength(stations.front() - 0.02));
  tube.bottom_tag = spec.trunk_tag;
  tube.cap_top = true;
  tube.top_apex = axis.PointAt(axis.ParamAtArcLength(std::max(apex_arc, stations.back() + 0.01)));
  tube.top_tag =
      surface.NominalRadiusAt(stations.back()) >= kTrunkMinRadiusM ? spec.trunk_tag : spec.twig_tag;
  StemMeshRange range;
  range.first_triangle = AppendTube(tube, geometry);
  range.end_triangle = geometry->triangles.size();
  range.sides = n;
  range.rings = static_cast<int>(stations.size());
  return range;
}

}  // namespace forestinv::sim
