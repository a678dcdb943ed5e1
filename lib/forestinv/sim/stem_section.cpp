#include "forestinv/sim/stem_section.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "forestinv/sim/tube_mesh.hpp"

namespace forestinv::sim {
namespace {

// A vertex this close to the plane (m) counts as on it: float vertices of a
// scene ≤ ~1 km across carry ~1e-5 m rounding.
constexpr double kOnPlaneM = 1e-7;

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; returns the hull counter-clockwise without repeats.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace

SectionMeasure MeasureSection(const SceneGeometry& geometry, size_t first_triangle, size_t end_triangle,
                              const Eigen::Vector3d& plane_point_m, const Eigen::Vector3d& plane_normal,
                              double max_distance_m) {
  const Eigen::Vector3d n = plane_normal.normalized();
  const Eigen::Vector3d u = PerpendicularTo(n), v = n.cross(u);
  std::vector<Eigen::Vector2d> cut;
  const auto keep = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - plane_point_m;
    if (d.norm() <= max_distance_m) cut.emplace_back(d.dot(u), d.dot(v));
  };
  end_triangle = std::min(end_triangle, geometry.triangles.size());
  for (size_t t = first_triangle; t < end_triangle; ++t) {
    Eigen::Vector3d p[3];
    double dist[3];
    for (int i = 0; i < 3; ++i) {
      p[i] = geometry.vertices[geometry.triangles[t][i]].cast<double>();
      dist[i] = n.dot(p[i] - plane_point_m);
    }
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      if (std::abs(dist[i]) <= kOnPlaneM) keep(p[i]);
      if ((dist[i] < -kOnPlaneM && dist[j] > kOnPlaneM) || (dist[i] > kOnPlaneM && dist[j] < -kOnPlaneM)) {
        const double f = dist[i] / (dist[i] - dist[j]);
        keep(p[i] + f * (p[j] - p[i]));
      }
    }
  }
  SectionMeasure m;
  m.num_points = static_cast<int>(cut.size());
  const std::vector<Eigen::Vector2d> hull = ConvexHull(cut);
  if (hull.size() < 3) return m;
  double area2 = 0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    m.girth_m += (b - a).norm();
    const double c = a.x() * b.y() - b.x() * a.y();
    area2 += c;
    weighted += c * (a + b);
  }
  if (!(area2 > 0)) return m;
  m.valid = true;
  m.area_m2 = 0.5 * area2;
  const Eigen::Vector2d centroid = weighted / (3 * area2);
  m.centroid_m = plane_point_m + centroid.x() * u + centroid.y() * v;
  return m;
}

}  // namespace forestinv::sim
