#pragma once
// A sparse voxel grid over a point cloud with each voxel's first and second
// moments, so that the covariance of any union of voxels is a sum of a few
// numbers per voxel instead of a pass over the points: the local PCA of the
// geometric segmenter (segment/voxel_features.hpp) runs once per voxel over
// its neighbouring voxels.
//
// Voxels are sorted by a packed (x, y, z) key with z fastest, so the voxels of
// one (x, y) column are one run, found through a hash of the columns. Points
// are sorted by (key, index): the layout, and every sum over it, depends only
// on the input, never on the thread count.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace forestinv::segment {

// Moments of a voxel's points about the voxel's own centre (small numbers, so
// sums stay exact enough for centimetre-scale covariances in UTM coordinates).
struct VoxelMoments {
  uint32_t count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();       // Σ (p − c)
  Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();    // Σ (p − c)(p − c)ᵀ
};

class VoxelGrid {
 public:
  // Throws Error when voxel_size_m is not > 0, a point is not finite, or the
  // points span more than ~2 million voxels along an axis.
  VoxelGrid(const std::vector<Eigen::Vector3d>& points, double voxel_size_m);

  double voxel_size_m() const { return voxel_size_m_; }
  size_t num_voxels() const { return keys_.size(); }
  size_t num_points() const { return point_order_.size(); }

  // Voxel of every input point (index into 0..num_voxels()−1).
  const std::vector<uint32_t>& voxel_of_point() const { return voxel_of_point_; }
  // Input indices of the points of voxel v: point_order()[voxel_begin(v) .. voxel_begin(v + 1)).
  uint32_t voxel_begin(size_t v) const { return voxel_begin_[v]; }
  const std::vector<uint32_t>& point_order() const { return point_order_; }
  const VoxelMoments& moments(size_t v) const { return moments_[v]; }
  // Centre of voxel v (m, input frame).
  Eigen::Vector3d Centre(size_t v) const;
  // Mean of the points of voxel v.
  Eigen::Vector3d Mean(size_t v) const { return Centre(v) + moments_[v].sum / moments_[v].count; }
  // Integer cell of voxel v.
  Eigen::Vector3i Cell(size_t v) const;

  // Calls visit(u) for every voxel u whose cell differs from v's by at most
  // `reach` along each axis and whose offset (dx, dy, dz) satisfies
  // dx² + dy² + dz² ≤ reach_sq (a ball of voxels), v itself included.
  template <class Visit>
  void ForEachNeighbour(size_t v, int reach, int reach_sq, Visit&& visit) const;

  // The voxel holding cell (x, y, z), or −1.
  int64_t Find(int64_t x, int64_t y, int64_t z) const;

 private:
  static constexpr uint64_t kAxisMask = (uint64_t{1} << 21) - 1;
  static uint64_t Key(int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x) << 42) | (static_cast<uint64_t>(y) << 21) | static_cast<uint64_t>(z);
  }
  static uint64_t ColumnKey(int64_t x, int64_t y) { return (static_cast<uint64_t>(x) << 21) | static_cast<uint64_t>(y); }
  // Voxels [first, last) of column (x, y), or an empty range.
  std::pair<uint32_t, uint32_t> Column(int64_t x, int64_t y) const {
    if (!dense_columns_.empty()) {
      const size_t c = static_cast<size_t>(x) * extent_.y() + y;
      return {dense_columns_[c], dense_columns_[c + 1]};
    }
    return HashedColumn(x, y);
  }
  std::pair<uint32_t, uint32_t> HashedColumn(int64_t x, int64_t y) const;
  // Sorts the points by (key, index): a counting sort by column, then by z within
  // each column, when the columns fit a dense table; else a comparison sort.
  void SortPoints(const std::vector<Eigen::Vector3d>& points, std::vector<uint64_t>* point_keys);

  double voxel_size_m_ = 1;
  Eigen::Vector3d origin_m_ = Eigen::Vector3d::Zero();  // minimum corner: cells are non-negative
  Eigen::Vector3i extent_ = Eigen::Vector3i::Zero();     // cells along each axis
  std::vector<uint64_t> keys_;                           // distinct voxel keys, ascending
  std::vector<uint32_t> voxel_begin_;                    // num_voxels() + 1 entries
  std::vector<uint32_t> point_order_;                    // input indices sorted by (key, index)
  std::vector<uint32_t> voxel_of_point_;
  std::vector<VoxelMoments> moments_;
  // Column (x, y) → its voxels: a dense table [x · extent_y + y] of first voxels
  // (one extra entry) when the box has at most kMaxDenseColumns columns, else a hash.
  std::vector<uint32_t> dense_columns_;
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> columns_;
};

template <class Visit>
void VoxelGrid::ForEachNeighbour(size_t v, int reach, int reach_sq, Visit&& visit) const {
  const Eigen::Vector3i c = Cell(v);
  for (int dx = -reach; dx <= reach; ++dx) {
    const int64_t x = c.x() + dx;
    if (x < 0 || x >= extent_.x()) continue;
    for (int dy = -reach; dy <= reach; ++dy) {
      const int64_t y = c.y() + dy;
      const int dxy_sq = dx * dx + dy * dy;
      if (y < 0 || y >= extent_.y() || dxy_sq > reach_sq) continue;
      const auto [first, last] = Column(x, y);
      if (first == last) continue;
      // Within the column the voxels are sorted by z: skip to the first at z ≥ c.z − reach.
      const uint64_t lo_key = Key(x, y, std::max<int64_t>(0, c.z() - reach));
      uint32_t u = first, hi = last;
      while (u < hi) {
        const uint32_t m = (u + hi) / 2;
        if (keys_[m] < lo_key) {
          u = m + 1;
        } else {
          hi = m;
        }
      }
      for (; u < last; ++u) {
        const int dz = static_cast<int>(static_cast<int64_t>(keys_[u] & kAxisMask) - c.z());
        if (dz > reach) break;
        if (dxy_sq + dz * dz <= reach_sq) visit(static_cast<size_t>(u));
      }
    }
  }
}

}  // namespace forestinv::segment
