#pragma once
// The plot a survey covers, for per-hectare figures: a configured boundary
// polygon, or the convex hull of points that mark the ground coverage (the
// DEM's valid cells, CoverageCorners; or the trajectory, which underestimates
// the plot by the scanner's reach on either side of the path).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "forestinv/core/raster.hpp"

namespace forestinv::report {

struct PlotArea {
  std::vector<Eigen::Vector2d> polygon_m;  // counter-clockwise, not closed (last ≠ first)
  double area_m2 = 0;
  std::string source;  // "boundary", "convex_hull" or "none" (no points)
};

// Convex hull, counter-clockwise from the lowest-x (then lowest-y) point,
// without collinear or repeated vertices (Andrew's monotone chain, O(n log n)).
// Fewer than three distinct non-collinear points give what is left (0–2
// points), an area of zero. Points that are not finite are ignored.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

// Area of a simple polygon by the shoelace formula (positive whatever the
// orientation); 0 for fewer than three vertices.
double PolygonAreaM2(const std::vector<Eigen::Vector2d>& polygon);

// Whether p lies inside the simple polygon or on its edge (even–odd rule).
bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

// Corners of the valid (not nodata) cells of `raster`, enough for a hull: their hull is the
// raster's coverage, edges included.
std::vector<Eigen::Vector2d> CoverageCorners(const Raster& raster);

// The configured boundary (x0, y0, x1, y1, ...; oriented counter-clockwise)
// when it is not empty, else the convex hull of `coverage_m`. Throws Error for
// a boundary with an odd count or fewer than three vertices.
PlotArea ResolvePlotArea(const std::vector<double>& boundary_xy_m,
                         const std::vector<Eigen::Vector2d>& coverage_m);

}  // namespace forestinv::report
