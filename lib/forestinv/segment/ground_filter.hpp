#pragma once
// The provisional ground of the geometric segmenter: the lowest point of each
// grid cell is a ground candidate; a candidate is ground when it lies close to
// a robust local plane through its neighbours' candidates (the lower envelope:
// candidates high above the plane — the tops of logs, rocks and shrubs that
// hide the ground — are trimmed in steps, so slopes are followed, not cut).
// The surface at each cell centre is a weighted plane through the ground
// candidates around it, and a point's height above ground is interpolated
// bilinearly between cell centres (exact on a planar slope of any angle).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"

namespace forestinv::segment {

// Ground height on a regular grid of cell centres (NaN where unknown).
struct GroundSurface {
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // corner of cell (0, 0)
  double cell_size_m = 1;
  int nx = 0, ny = 0;
  std::vector<float> height_m;  // nx * ny, row-major in y: index = y * nx + x

  // Ground height below (x, y): bilinear between the four nearest cell centres,
  // or the nearest centre's height when a corner is unknown; NaN when that is
  // unknown too (or outside the grid).
  double HeightAt(double x, double y) const;
};

struct GroundFilterResult {
  GroundSurface surface;
  std::vector<float> height_above_ground_m;  // per input point (NaN where no surface)
  size_t seed_cells = 0;    // cells holding points
  size_t ground_cells = 0;  // cells whose lowest point was judged ground
};

// Throws Error when the points span more than ~64 million cells.
GroundFilterResult FilterGround(const std::vector<Eigen::Vector3d>& points, const config::SegmentOptions& options);

}  // namespace forestinv::segment
