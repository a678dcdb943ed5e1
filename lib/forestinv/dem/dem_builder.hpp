#pragma once
// The DEM of the normalize-dem stage: ground points → thinned (lowest per
// cell) → outliers above/below their neighbours rejected → Delaunay TIN →
// linear interpolation at raster cell centres, as in the paper's 0.5 m
// TIN-interpolated DEM. Borders just outside the TIN's hull and the rims of
// gaps too wide for the TIN are filled from the local ground plane; cells far
// from any ground point are nodata.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "forestinv/config/dem_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/core/raster.hpp"

namespace forestinv::dem {

// An XY box in map coordinates (metres); the DEM covers it, snapped outwards
// to multiples of the cell size.
struct DemExtent {
  double min_x_m = 0, min_y_m = 0, max_x_m = 0, max_y_m = 0;
};

struct DemResult {
  Raster dem;  // nodata = Raster::nodata (−9999)
  // What happened to the ground points.
  size_t ground_points_in = 0;           // as given (non-finite ones included)
  size_t ground_points_thinned = 0;      // after keeping the lowest per thin_cell_m cell
  size_t rejected_above_neighbours = 0;  // vegetation, logs, rock tops
  size_t rejected_below_neighbours = 0;  // noise below the ground
  size_t unjudged_points = 0;            // too few neighbours to judge; kept
  size_t ground_points_used = 0;         // TIN vertices
  size_t tin_triangles = 0;
  // What happened to the cells (tin + filled + nodata = all).
  size_t tin_cells = 0;     // interpolated in a triangle with edges ≤ max_tin_edge_m
  size_t gap_cells = 0;     // of tin_cells, no ground point within one cell: a bridged gap
  size_t filled_cells = 0;  // from the plane of the nearest ground: outside the hull (within
                            // max_extrapolation_m) or in a longer triangle (within max_distance_to_ground_m)
  size_t nodata_cells = 0;
  double max_gap_m = 0;     // largest distance from a data cell's centre to its nearest ground point
  double build_s = 0;
};

// The raster grid for `extent`: origin and size snapped outwards to multiples
// of cell_size_m, all cells nodata. Throws Error for an empty or non-finite box.
Raster MakeDemGrid(const DemExtent& extent, double cell_size_m);

// Builds the DEM over `extent` from ground points. Parallel; the result does
// not depend on the thread count. With no usable ground point every cell is
// nodata (not an error: the caller decides whether that is fatal).
DemResult BuildDem(const std::vector<Eigen::Vector3d>& ground_points, const DemExtent& extent,
                   const config::DemOptions& options);

// The XY bounding box of a cloud (throws Error when it is empty).
DemExtent CloudExtent(const PointCloud& cloud);

// The points whose `label_field` equals SemanticClass::kGround (throws Error
// naming the field when the cloud has none).
std::vector<Eigen::Vector3d> GroundPoints(const PointCloud& cloud, const std::string& label_field = "label");

}  // namespace forestinv::dem
