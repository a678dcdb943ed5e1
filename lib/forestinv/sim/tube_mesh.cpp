#include "forestinv/sim/tube_mesh.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

double PolygonGirthScale(int sides) {
  const double half = kPi / sides;
  return half / std::sin(half);
}

Eigen::Vector3d PerpendicularTo(const Eigen::Vector3d& axis) {
  // Prefer the horizontal direction, which is well defined for the near-
  // vertical stems and near-horizontal logs and branches built here.
  Eigen::Vector3d p = axis.cross(Eigen::Vector3d::UnitZ());
  if (p.norm() < 1e-6) p = axis.cross(Eigen::Vector3d::UnitX());
  return p.normalized();
}

size_t AppendTube(const Tube& tube, SceneGeometry* geometry) {
  const size_t first_triangle = geometry->triangles.size();
  if (tube.rings.size() < 1) return first_triangle;
  const int n = static_cast<int>(tube.rings.front().size());
  std::vector<int> starts;
  for (const Ring& ring : tube.rings) {
    starts.push_back(static_cast<int>(geometry->vertices.size()));
    for (const Eigen::Vector3d& p : ring) geometry->AddVertex(p.cast<float>());
  }
  for (size_t i = 0; i + 1 < tube.rings.size(); ++i) {
    const int lo = starts[i], hi = starts[i + 1];
    for (int k = 0; k < n; ++k) {
      const int k1 = (k + 1) % n;
      geometry->AddIndexedTriangle(lo + k, lo + k1, hi + k1, tube.segment_tags[i]);
      geometry->AddIndexedTriangle(lo + k, hi + k1, hi + k, tube.segment_tags[i]);
    }
  }
  if (tube.cap_bottom) {
    const int apex = geometry->AddVertex(tube.bottom_apex.cast<float>());
    for (int k = 0; k < n; ++k) {
      geometry->AddIndexedTriangle(starts.front() + (k + 1) % n, starts.front() + k, apex, tube.bottom_tag);
    }
  }
  if (tube.cap_top) {
    const int apex = geometry->AddVertex(tube.top_apex.cast<float>());
    for (int k = 0; k < n; ++k) {
      geometry->AddIndexedTriangle(starts.back() + k, starts.back() + (k + 1) % n, apex, tube.top_tag);
    }
  }
  return first_triangle;
}

std::vector<Ring> CircularRings(const std::vector<Eigen::Vector3d>& centres, const std::vector<double>& radii,
                                int sides) {
  std::vector<Ring> rings;
  const size_t m = centres.size();
  if (m < 2) return rings;
  const double scale = PolygonGirthScale(sides);
  Eigen::Vector3d normal = PerpendicularTo((centres[1] - centres[0]).normalized());
  for (size_t i = 0; i < m; ++i) {
    // Tangent: central difference inside, one-sided at the ends.
    const Eigen::Vector3d& a = centres[i == 0 ? 0 : i - 1];
    const Eigen::Vector3d& b = centres[i + 1 < m ? i + 1 : m - 1];
    const Eigen::Vector3d tangent = (b - a).normalized();
    // Discrete parallel transport (Bishop 1975) for the gentle bends here:
    // project the previous normal onto the new ring plane, so rings do not twist.
    normal = (normal - normal.dot(tangent) * tangent).normalized();
    const Eigen::Vector3d binormal = tangent.cross(normal);
    Ring ring(sides);
    for (int k = 0; k < sides; ++k) {
      const double th = 2 * kPi * k / sides;
      ring[k] = centres[i] + scale * radii[i] * (std::cos(th) * normal + std::sin(th) * binormal);
    }
    rings.push_back(std::move(ring));
  }
  return rings;
}

}  // namespace forestinv::sim
