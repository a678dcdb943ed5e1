#pragma once
// A bucket grid over the XY positions of points, for the neighbourhood and
// nearest-point queries of the DEM (outlier check, distance-to-ground masks).
// Buckets are stored compressed (one offset per cell, indices in cell order),
// so the memory is one int per point plus one per cell.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace forestinv::dem {

class PointGrid {
 public:
  // `cell_size_m` is a request: it grows when the points' box would otherwise
  // need more than max(2^22, 4 per point) cells.
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell_size_m);

  // Calls f(index) for every point whose XY distance to (x, y) is ≤ radius_m,
  // in a fixed order (by cell, then by index).
  template <class F>
  void ForEachWithin(double x_m, double y_m, double radius_m, F&& f) const;

  // The index of the point nearest to (x, y) in XY among those within
  // max_distance_m, or -1; *distance_m gets its distance (+inf when none).
  // Ties go to the lowest index.
  int64_t Nearest(double x_m, double y_m, double max_distance_m, double* distance_m) const;

  double cell_size_m() const { return cell_m_; }

 private:
  // Cell coordinates, clamped so far-away queries cannot overflow an int.
  static int ToCell(double f) { return static_cast<int>(std::max(-1e9, std::min(1e9, std::floor(f)))); }
  int CellCol(double x_m) const { return ToCell((x_m - min_x_m_) / cell_m_); }
  int CellRow(double y_m) const { return ToCell((y_m - min_y_m_) / cell_m_); }

  const std::vector<Eigen::Vector3d>* points_;
  double min_x_m_ = 0, min_y_m_ = 0, cell_m_ = 1;
  int cols_ = 0, rows_ = 0;
  std::vector<uint32_t> start_;  // cols_·rows_ + 1 offsets into index_
  std::vector<uint32_t> index_;
};

template <class F>
void PointGrid::ForEachWithin(double x_m, double y_m, double radius_m, F&& f) const {
  if (index_.empty()) return;
  const int c0 = std::max(0, CellCol(x_m - radius_m)), c1 = std::min(cols_ - 1, CellCol(x_m + radius_m));
  const int r0 = std::max(0, CellRow(y_m - radius_m)), r1 = std::min(rows_ - 1, CellRow(y_m + radius_m));
  const double r2 = radius_m * radius_m;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const size_t cell = static_cast<size_t>(r) * cols_ + c;
      for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
        const Eigen::Vector3d& p = (*points_)[index_[k]];
        const double dx = p.x() - x_m, dy = p.y() - y_m;
        if (dx * dx + dy * dy <= r2) f(static_cast<size_t>(index_[k]));
      }
    }
  }
}

}  // namespace forestinv::dem
