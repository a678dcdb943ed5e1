#include "forestinv/dem/ground_tin.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace forestinv::dem {

namespace {

std::vector<Eigen::Vector2d> Xy(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> xy(points.size());
  for (size_t i = 0; i < points.size(); ++i) xy[i] = points[i].head<2>();
  return xy;
}

// The closest point to q on segment a-b and its parameter t ∈ [0, 1] from a.
Eigen::Vector2d ClosestOnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q,
                                 double* t) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  *t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + *t * ab;
}

}  // namespace

GroundTin::GroundTin(std::vector<Eigen::Vector3d> points) : points_(std::move(points)), delaunay_(Xy(points_)) {}

GroundTin::Probe GroundTin::At(double x_m, double y_m, int32_t hint) const {
  const GridPoint q = delaunay_.frame().ToGrid(x_m, y_m);
  Probe probe;
  probe.triangle = delaunay_.Locate(q, hint);
  const auto& tris = delaunay_.triangles();
  const Eigen::Vector2d xy(x_m, y_m);
  if (!delaunay_.IsGhost(probe.triangle)) {
    // Barycentric weights from the snapped vertices, so that the weights agree
    // with the exact predicates that chose the triangle; the query itself is
    // used unsnapped (its own snap would only add error).
    const auto& v = tris[probe.triangle].v;
    const Eigen::Vector2d a = delaunay_.VertexXY(v[0]), b = delaunay_.VertexXY(v[1]), c = delaunay_.VertexXY(v[2]);
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& w) { return u.x() * w.y() - u.y() * w.x(); };
    const double wa = cross(c - b, xy - b) / area, wb = cross(a - c, xy - c) / area;
    const double wc = 1.0 - wa - wb;
    probe.inside = true;
    probe.longest_edge_m = std::sqrt(std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
    probe.z_m = wa * points_[v[0]].z() + wb * points_[v[1]].z() + wc * points_[v[2]].z();
    return probe;
  }
  // Outside: the distance from an exterior point to a convex boundary has one
  // local minimum along it (at the point's projection onto the hull), so
  // walking the ring of ghosts from the located one while the distance drops
  // finds the nearest hull edge.
  const auto edge_distance = [&](int32_t g, double* t, Eigen::Vector2d* closest) {
    const auto& v = tris[g].v;
    *closest = ClosestOnSegment(delaunay_.VertexXY(v[0]), delaunay_.VertexXY(v[1]), xy, t);
    return (*closest - xy).norm();
  };
  double t = 0;
  Eigen::Vector2d closest;
  int32_t best = probe.triangle;
  double best_d = edge_distance(best, &t, &closest);
  const size_t max_steps = tris.size();
  for (int dir = 0; dir < 2; ++dir) {  // n[0] is the next ghost, n[1] the previous one
    for (size_t step = 0; step < max_steps; ++step) {
      const int32_t g = tris[best].n[dir];
      double tg = 0;
      Eigen::Vector2d cg;
      const double d = edge_distance(g, &tg, &cg);
      if (!(d < best_d)) break;
      best = g, best_d = d;
    }
  }
  const auto& v = tris[best].v;
  probe.triangle = best;
  probe.nearest_xy = ClosestOnSegment(delaunay_.VertexXY(v[0]), delaunay_.VertexXY(v[1]), xy, &t);
  probe.hull_distance_m = best_d;
  probe.z_m = (1 - t) * points_[v[0]].z() + t * points_[v[1]].z();
  return probe;
}

}  // namespace forestinv::dem
