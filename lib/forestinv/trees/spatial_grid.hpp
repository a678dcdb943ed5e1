#pragma once
// Radius search over a fixed set of 3-D points: a uniform grid whose non-empty
// cells are sorted by a packed (x, y, z) cell key. z is the fastest-varying part
// of the key, so the cells of one (x, y) column within a z range are one run of
// cells, and their points one run of points: a query with radius ≤ cell size
// reads nine such runs, found through a hash of the columns, and no pointer
// chasing as in a k-d tree.
//
// Built once, read-only afterwards: queries may run in parallel. The layout
// depends only on the input (points are sorted by cell key, then by index), so
// the order in which neighbours are visited is the same for any thread count.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace forestinv::trees {

class SpatialGrid {
 public:
  // Throws Error when cell_size_m is not > 0, a point is not finite, or the
  // points span more than ~2 million cells along an axis.
  SpatialGrid(const std::vector<Eigen::Vector3d>& points, double cell_size_m);

  size_t size() const { return index_.size(); }
  double cell_size_m() const { return cell_size_m_; }
  // The point indices in grid order (by cell, then index): iterating queries in
  // this order keeps neighbouring queries on neighbouring memory.
  const std::vector<uint32_t>& order() const { return index_; }

  // Calls visit(index, squared_distance) for every point within radius_m of
  // `query` (‖p − query‖ ≤ radius_m), the query itself included when it is one
  // of the points. Order: by cell, then by index (deterministic, not sorted).
  // visit may return void, or bool where false stops the search early.
  template <class Visit>
  void ForEachWithin(const Eigen::Vector3d& query, double radius_m, Visit&& visit) const;

  // Indices of the points within radius_m of `query`, ascending.
  std::vector<uint32_t> RadiusSearch(const Eigen::Vector3d& query, double radius_m) const;

  // Cell-wise access, for callers that work on every point (DBSCAN): the cells
  // around a cell are looked up once for all the points in it. Cells are numbered
  // 0..num_cells()−1 in key order; positions k refer to grid order (point
  // order()[k] is at sorted_point(k)).
  struct Range {
    uint32_t begin = 0, end = 0;  // [begin, end): cells or positions, as stated
  };
  size_t num_cells() const { return cell_keys_.size(); }
  // Positions of the points in cell `cell`.
  Range CellPoints(size_t cell) const { return {cell_begin_[cell], cell_begin_[cell + 1]}; }
  // Positions of the points in the cells [cells.begin, cells.end).
  Range PointsOfCells(Range cells) const { return {cell_begin_[cells.begin], cell_begin_[cells.end]}; }
  const Eigen::Vector3d& sorted_point(uint32_t k) const { return points_[k]; }
  // Cell runs (ranges of cell numbers) holding every cell within `reach` cells of
  // `cell` along each axis, the cell itself included.
  void NeighbourCells(size_t cell, int reach, std::vector<Range>* cell_runs) const;
  // Position ranges holding every point within radius_m of any point of `cell`.
  void CellNeighbourhood(size_t cell, double radius_m, std::vector<Range>* ranges) const;
  // ForEachWithin over the points of `ranges` only (positions, e.g. from
  // CellNeighbourhood of the query's cell).
  template <class Visit>
  void ForEachWithinRanges(const std::vector<Range>& ranges, const Eigen::Vector3d& query, double radius_m,
                           Visit&& visit) const;

 private:
  struct Cell {
    int64_t x, y, z;
  };
  Cell CellOf(const Eigen::Vector3d& p) const;
  static uint64_t Key(int64_t x, int64_t y, int64_t z);
  static Cell Unpack(uint64_t key);
  // Cells (x, y, z_lo..z_hi) as a run of cell numbers (empty when none).
  Range ColumnCells(int64_t x, int64_t y, int64_t z_lo, int64_t z_hi) const;
  // Cell runs of the box of cells lo..hi (clamped to the grid).
  void BoxCells(const Cell& lo, const Cell& hi, std::vector<Range>* cell_runs) const;

  double cell_size_m_ = 1;
  Eigen::Vector3d origin_m_ = Eigen::Vector3d::Zero();  // minimum corner: keys stay non-negative
  Cell extent_{0, 0, 0};                                // cells along each axis
  std::vector<Eigen::Vector3d> points_;  // sorted by (cell key, index)
  std::vector<uint32_t> index_;          // original index of points_[k]
  std::vector<uint64_t> cell_keys_;      // distinct keys, ascending
  std::vector<uint32_t> cell_begin_;     // first position of cell c; one extra entry = size()
  // Column (x, y) → its cells [first, last) in cell_keys_.
  std::unordered_map<uint64_t, Range> columns_;
};

template <class Visit>
void SpatialGrid::ForEachWithinRanges(const std::vector<Range>& ranges, const Eigen::Vector3d& query,
                                      double radius_m, Visit&& visit) const {
  const double r2 = radius_m * radius_m;
  for (const Range& range : ranges) {
    for (uint32_t k = range.begin; k < range.end; ++k) {
      const double d2 = (points_[k] - query).squaredNorm();
      if (d2 > r2) continue;
      if constexpr (std::is_same_v<decltype(visit(index_[k], d2)), bool>) {
        if (!visit(index_[k], d2)) return;
      } else {
        visit(index_[k], d2);
      }
    }
  }
}

template <class Visit>
void SpatialGrid::ForEachWithin(const Eigen::Vector3d& query, double radius_m, Visit&& visit) const {
  if (points_.empty() || !(radius_m >= 0)) return;
  std::vector<Range> ranges;
  BoxCells(CellOf(query - Eigen::Vector3d::Constant(radius_m)), CellOf(query + Eigen::Vector3d::Constant(radius_m)),
           &ranges);
  for (Range& r : ranges) r = PointsOfCells(r);
  ForEachWithinRanges(ranges, query, radius_m, std::forward<Visit>(visit));
}

}  // namespace forestinv::trees
