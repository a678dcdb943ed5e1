#include "forestinv/dem/ground_thin.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "forestinv/core/error.hpp"

namespace forestinv::dem {

namespace {

struct Keyed {
  int64_t cell;
  double z;
  uint32_t index;
  // A total order (cell, z, index): the sorted sequence, and so the choice of
  // the lowest point, is unique whatever the sort's scheduling.
  bool operator<(const Keyed& o) const {
    if (cell != o.cell) return cell < o.cell;
    if (z != o.z) return z < o.z;
    return index < o.index;
  }
};

}  // namespace

std::vector<Eigen::Vector3d> ThinLowest(const std::vector<Eigen::Vector3d>& points, double cell_m) {
  if (!(cell_m > 0) || !std::isfinite(cell_m)) throw Error("ThinLowest: cell size must be > 0");
  if (points.size() >= UINT32_MAX) throw Error("ThinLowest: too many points");
  std::vector<uint32_t> finite;
  finite.reserve(points.size());
  double min_x = INFINITY, min_y = INFINITY, max_x = -INFINITY, max_y = -INFINITY;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    finite.push_back(static_cast<uint32_t>(i));
    min_x = std::min(min_x, points[i].x()), max_x = std::max(max_x, points[i].x());
    min_y = std::min(min_y, points[i].y()), max_y = std::max(max_y, points[i].y());
  }
  if (finite.empty()) return {};
  // Cell indices relative to the cell holding the box's south-west corner.
  const double col0 = std::floor(min_x / cell_m), row0 = std::floor(min_y / cell_m);
  const auto cols = static_cast<int64_t>(std::floor(max_x / cell_m) - col0) + 1;
  const auto rows = static_cast<int64_t>(std::floor(max_y / cell_m) - row0) + 1;
  std::vector<Keyed> keyed(finite.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, finite.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t k = range.begin(); k != range.end(); ++k) {
      const Eigen::Vector3d& p = points[finite[k]];
      const auto col = static_cast<int64_t>(std::floor(p.x() / cell_m) - col0);
      const auto row = static_cast<int64_t>(std::floor(p.y() / cell_m) - row0);
      keyed[k] = {row * cols + col, p.z(), finite[k]};
    }
  });
  std::vector<Eigen::Vector3d> out;
  // A dense table of cells when it is not much larger than the input: one
  // pass keeps each cell's lowest point, in O(n). Sparse boxes (a long
  // transect) sort instead.
  const double cells = static_cast<double>(cols) * static_cast<double>(rows);
  if (cells <= std::max(4.0 * static_cast<double>(keyed.size()), double(1 << 20))) {
    std::vector<uint32_t> lowest(static_cast<size_t>(cells), UINT32_MAX);
    for (size_t k = 0; k < keyed.size(); ++k) {
      uint32_t& best = lowest[static_cast<size_t>(keyed[k].cell)];
      if (best == UINT32_MAX || keyed[k] < keyed[best]) best = static_cast<uint32_t>(k);
    }
    for (uint32_t k : lowest) {
      if (k != UINT32_MAX) out.push_back(points[keyed[k].index]);
    }
    return out;
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());
  for (size_t k = 0; k < keyed.size(); ++k) {
    if (k == 0 || keyed[k].cell != keyed[k - 1].cell) out.push_back(points[keyed[k].index]);
  }
  return out;
}

}  // namespace forestinv::dem
