#pragma once
// Radius search over a fixed set of 3-D points: a uniform grid whose cells are
// sorted by a packed (x, y, z) cell key. DBSCAN asks every point for its ε
// neighbours; with cell = ε a query reads the 3 × 3 columns around the point,
// and because z is the fastest-varying part of the key, the three cells of a
// column are one contiguous run of points: nine lookups per query, and no
// pointer chasing as in a k-d tree.
//
// Built once, read-only afterwards: queries may run in parallel. The layout
// depends only on the input (points are sorted by cell key, then by index), so
// the order in which neighbours are visited is the same for any thread count.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <type_traits>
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

 private:
  struct Cell {
    int64_t x, y, z;
  };
  Cell CellOf(const Eigen::Vector3d& p) const;
  static uint64_t Key(int64_t x, int64_t y, int64_t z);
  // Points of the cells (x, y, z_lo..z_hi): [*begin, *end) into sorted arrays.
  void ColumnRange(int64_t x, int64_t y, int64_t z_lo, int64_t z_hi, uint32_t* begin, uint32_t* end) const;

  double cell_size_m_ = 1;
  Eigen::Vector3d origin_m_ = Eigen::Vector3d::Zero();  // minimum corner: keys stay non-negative
  Cell extent_{0, 0, 0};                                // cells along each axis
  std::vector<Eigen::Vector3d> points_;  // sorted by (cell key, index)
  std::vector<uint32_t> index_;          // original index of points_[k]
  std::vector<uint64_t> cell_keys_;      // distinct keys, ascending
  std::vector<uint32_t> cell_begin_;     // first point of cell k; one extra entry = size()
};

template <class Visit>
void SpatialGrid::ForEachWithin(const Eigen::Vector3d& query, double radius_m, Visit&& visit) const {
  if (points_.empty() || !(radius_m >= 0)) return;
  const double r2 = radius_m * radius_m;
  const Cell lo = CellOf(query - Eigen::Vector3d::Constant(radius_m));
  const Cell hi = CellOf(query + Eigen::Vector3d::Constant(radius_m));
  for (int64_t x = std::max<int64_t>(lo.x, 0); x <= std::min(hi.x, extent_.x - 1); ++x) {
    for (int64_t y = std::max<int64_t>(lo.y, 0); y <= std::min(hi.y, extent_.y - 1); ++y) {
      uint32_t begin = 0, end = 0;
      ColumnRange(x, y, std::max<int64_t>(lo.z, 0), std::min(hi.z, extent_.z - 1), &begin, &end);
      for (uint32_t k = begin; k < end; ++k) {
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
}

}  // namespace forestinv::trees
