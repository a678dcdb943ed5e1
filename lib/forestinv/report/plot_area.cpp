#include "forestinv/report/plot_area.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::report {

namespace {

// z of (a − o) × (b − o): > 0 when o → a → b turns left.
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return twice / 2;
}

}  // namespace

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points) {
  points.erase(
      std::remove_if(points.begin(), points.end(), [](const Eigen::Vector2d& p) { return !p.allFinite(); }),
      points.end());
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  // Lower hull left to right, then upper hull right to left; popping on
  // "not a strict left turn" drops collinear points.
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (const Eigen::Vector2d& p : points) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  const size_t lower = k + 1;
  for (size_t i = points.size() - 1; i-- > 0;) {
    while (k >= lower && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point is the first again
  return hull;
}

double PolygonAreaM2(const std::vector<Eigen::Vector2d>& polygon) {
  return polygon.size() < 3 ? 0.0 : std::abs(SignedArea(polygon));
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  if (polygon.size() < 3) return false;
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    // On the edge a–b: collinear and within its bounding box.
    if (Cross(a, b, p) == 0 && p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) &&
        p.y() >= std::min(a.y(), b.y()) && p.y() <= std::max(a.y(), b.y())) {
      return true;
    }
    // Even–odd: the edge crosses the horizontal ray to the right of p.
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

std::vector<Eigen::Vector2d> CoverageCorners(const Raster& raster) {
  // Per row only the outer corners of its westernmost and easternmost valid
  // cells: every other cell's corners lie on the segments between them, on
  // the same two horizontal lines, so the hull is the same.
  std::vector<Eigen::Vector2d> corners;
  const double c = raster.cell_size_m;
  for (int row = 0; row < raster.height; ++row) {
    int first = -1, last = -1;
    for (int col = 0; col < raster.width; ++col) {
      if (raster.IsNodata(raster.At(row, col))) continue;
      if (first < 0) first = col;
      last = col;
    }
    if (first < 0) continue;
    const double west = raster.origin_x_m + first * c, east = raster.origin_x_m + (last + 1) * c;
    const double north = raster.origin_y_m - row * c, south = north - c;
    corners.emplace_back(west, north);
    corners.emplace_back(west, south);
    corners.emplace_back(east, north);
    corners.emplace_back(east, south);
  }
  return corners;
}

PlotArea ResolvePlotArea(const std::vector<double>& boundary_xy_m,
                         const std::vector<Eigen::Vector2d>& coverage_m) {
  PlotArea area;
  if (!boundary_xy_m.empty()) {
    if (boundary_xy_m.size() % 2 != 0 || boundary_xy_m.size() < 6) {
      throw Error("report.boundary_xy_m: expected x, y pairs of at least three vertices (got " +
                  std::to_string(boundary_xy_m.size()) + " numbers)");
    }
    for (size_t i = 0; i + 1 < boundary_xy_m.size(); i += 2) {
      area.polygon_m.emplace_back(boundary_xy_m[i], boundary_xy_m[i + 1]);
    }
    if (SignedArea(area.polygon_m) < 0) std::reverse(area.polygon_m.begin(), area.polygon_m.end());
    area.source = "boundary";
  } else {
    area.polygon_m = ConvexHull(coverage_m);
    area.source = area.polygon_m.empty() ? "none" : "convex_hull";
  }
  area.area_m2 = PolygonAreaM2(area.polygon_m);
  return area;
}

}  // namespace forestinv::report
