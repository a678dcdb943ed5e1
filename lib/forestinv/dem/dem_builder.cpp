#include "forestinv/dem/dem_builder.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/dem/ground_outliers.hpp"
#include "forestinv/dem/ground_plane.hpp"
#include "forestinv/dem/ground_thin.hpp"
#include "forestinv/dem/ground_tin.hpp"
#include "forestinv/dem/point_grid.hpp"

namespace forestinv::dem {

namespace {

enum CellKind : uint8_t { kNodata, kTin, kGap, kFilled };

// The trimmed plane through the ground points within radius_m of `at`.
PlaneFit FitLocalPlane(const std::vector<Eigen::Vector3d>& points, const PointGrid& grid, const Eigen::Vector2d& at,
                       double radius_m, const config::DemOptions& options) {
  std::vector<Eigen::Vector3d> offsets;
  grid.ForEachWithin(at.x(), at.y(), radius_m, [&](size_t j) {
    offsets.push_back(points[j] - Eigen::Vector3d(at.x(), at.y(), 0.0));
  });
  return FitTrimmedPlane(offsets, options.max_above_neighbours_m, options.max_below_neighbours_m);
}

// Fill values for cells the TIN does not interpolate. Both use the slope of a
// plane fitted to the nearby ground rather than one triangle's: hull triangles
// are often slivers whose tilt across the hull is set by centimetres of noise,
// and a long triangle across a gap joins ground metres apart.
// Outside the hull: the TIN's value at the nearest hull point, continued along
// the local slope, so the fill meets the TIN without a step.
double ExtrapolateFromHull(const GroundTin::Probe& probe, const Eigen::Vector2d& cell,
                           const std::vector<Eigen::Vector3d>& points, const PointGrid& grid, double radius_m,
                           const config::DemOptions& options) {
  const PlaneFit plane = FitLocalPlane(points, grid, probe.nearest_xy, radius_m, options);
  return probe.z_m + plane.gradient.dot(cell - probe.nearest_xy);
}
// In a gap: the plane of the ground around the nearest ground point.
double ExtrapolateFromGround(const Eigen::Vector3d& nearest, const Eigen::Vector2d& cell,
                             const std::vector<Eigen::Vector3d>& points, const PointGrid& grid, double radius_m,
                             const config::DemOptions& options) {
  const PlaneFit plane = FitLocalPlane(points, grid, nearest.head<2>(), radius_m, options);
  if (!plane.ok) return nearest.z();
  return plane.height_m + plane.gradient.dot(cell - nearest.head<2>());
}

}  // namespace

Raster MakeDemGrid(const DemExtent& e, double cell_size_m) {
  if (!(cell_size_m > 0)) throw Error("dem: cell size must be > 0");
  if (!std::isfinite(e.min_x_m) || !std::isfinite(e.min_y_m) || !std::isfinite(e.max_x_m) ||
      !std::isfinite(e.max_y_m) || e.max_x_m < e.min_x_m || e.max_y_m < e.min_y_m) {
    throw Error("dem: the map extent is empty or not finite");
  }
  const double c0 = std::floor(e.min_x_m / cell_size_m), c1 = std::ceil(e.max_x_m / cell_size_m);
  const double r0 = std::floor(e.min_y_m / cell_size_m), r1 = std::ceil(e.max_y_m / cell_size_m);
  const double cells = std::max(1.0, c1 - c0) * std::max(1.0, r1 - r0);
  if (cells > 2e9) throw Error("dem: the map extent needs " + std::to_string(cells) + " cells");
  const int width = static_cast<int>(std::max(1.0, c1 - c0)), height = static_cast<int>(std::max(1.0, r1 - r0));
  Raster raster(width, height, c0 * cell_size_m, r1 * cell_size_m, cell_size_m, 0.0f);
  std::fill(raster.values.begin(), raster.values.end(), raster.nodata);
  return raster;
}

DemResult BuildDem(const std::vector<Eigen::Vector3d>& ground_points, const DemExtent& extent,
                   const config::DemOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  DemResult result;
  result.dem = MakeDemGrid(extent, options.cell_size_m);
  Raster& dem = result.dem;
  result.ground_points_in = ground_points.size();

  std::vector<Eigen::Vector3d> thinned = ThinLowest(ground_points, options.thin_cell_m);
  result.ground_points_thinned = thinned.size();
  GroundOutlierResult filtered = RejectGroundOutliers(thinned, options);
  thinned.clear();
  thinned.shrink_to_fit();
  result.rejected_above_neighbours = filtered.rejected_above;
  result.rejected_below_neighbours = filtered.rejected_below;
  result.unjudged_points = filtered.unjudged;

  const GroundTin tin(std::move(filtered.kept));
  const std::vector<Eigen::Vector3d>& points = tin.points();
  result.ground_points_used = tin.delaunay().NumVertices();
  result.tin_triangles = tin.delaunay().NumFiniteTriangles();
  const double reach_m = std::max(options.max_extrapolation_m, options.max_distance_to_ground_m);
  // Buckets about as large as the DEM cells: nearest-point searches then touch
  // a few dozen points, and the gradient fits a few hundred.
  const PointGrid grid(points, std::max(options.cell_size_m, options.thin_cell_m));
  const double plane_radius_m = std::max(options.neighbour_radius_m, 2 * options.cell_size_m);

  std::vector<uint8_t> kind(dem.values.size(), kNodata);
  std::vector<double> gap(static_cast<size_t>(dem.height), 0.0);
  // Rows are independent: each walks its cells west to east from triangle 0,
  // so no value depends on which thread did which row.
  tbb::parallel_for(tbb::blocked_range<int>(0, dem.height), [&](const tbb::blocked_range<int>& rows) {
    for (int r = rows.begin(); r != rows.end(); ++r) {
      int32_t hint = 0;
      for (int c = 0; c < dem.width; ++c) {
        const double x = dem.CellCentreX(c), y = dem.CellCentreY(r);
        double distance_m;
        const int64_t nearest = tin.IsEmpty() ? -1 : grid.Nearest(x, y, reach_m, &distance_m);
        if (nearest < 0) continue;
        const GroundTin::Probe probe = tin.At(x, y, hint);
        hint = probe.triangle;
        const Eigen::Vector2d centre(x, y);
        const size_t cell = static_cast<size_t>(r) * dem.width + c;
        if (probe.inside) {
          if (distance_m > options.max_distance_to_ground_m) continue;
          if (probe.longest_edge_m <= options.max_tin_edge_m) {
            dem.values[cell] = static_cast<float>(probe.z_m);
            kind[cell] = distance_m > options.cell_size_m ? kGap : kTin;
          } else {
            dem.values[cell] = static_cast<float>(
                ExtrapolateFromGround(points[nearest], centre, points, grid, plane_radius_m, options));
            kind[cell] = kFilled;
          }
        } else {
          if (distance_m > options.max_extrapolation_m) continue;
          dem.values[cell] = static_cast<float>(ExtrapolateFromHull(probe, centre, points, grid, plane_radius_m, options));
          kind[cell] = kFilled;
        }
        gap[r] = std::max(gap[r], distance_m);
      }
    }
  });
  for (uint8_t k : kind) {
    result.tin_cells += k == kTin || k == kGap;
    result.gap_cells += k == kGap;
    result.filled_cells += k == kFilled;
    result.nodata_cells += k == kNodata;
  }
  for (double g : gap) result.max_gap_m = std::max(result.max_gap_m, g);
  result.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

DemExtent CloudExtent(const PointCloud& cloud) {
  DemExtent e{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const Eigen::Vector3d& p : cloud.xyz) {
    if (!p.allFinite()) continue;
    e.min_x_m = std::min(e.min_x_m, p.x()), e.max_x_m = std::max(e.max_x_m, p.x());
    e.min_y_m = std::min(e.min_y_m, p.y()), e.max_y_m = std::max(e.max_y_m, p.y());
  }
  if (!(e.max_x_m >= e.min_x_m)) throw Error("dem: the cloud has no finite point to take an extent from");
  return e;
}

std::vector<Eigen::Vector3d> GroundPoints(const PointCloud& cloud, const std::string& label_field) {
  const PointField* labels = cloud.FindField(label_field);
  if (labels == nullptr) throw Error("dem: the cloud has no \"" + label_field + "\" field to pick ground from");
  const double ground = static_cast<double>(SemanticClass::kGround);
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (labels->values[i] == ground) out.push_back(cloud.xyz[i]);
  }
  return out;
}

}  // namespace forestinv::dem
