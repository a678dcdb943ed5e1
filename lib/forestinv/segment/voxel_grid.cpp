#include "forestinv/segment/voxel_grid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {

namespace {

constexpr int64_t kMaxCellsPerAxis = (int64_t{1} << 21) - 1;
// Up to this many (x, y) columns (64 MB of table) are indexed densely.
constexpr double kMaxDenseColumns = 16e6;

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  bool finite = true;
};

Box Bounds(const std::vector<Eigen::Vector3d>& points) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 4096), Box(),
      [&](const tbb::blocked_range<size_t>& r, Box b) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const Eigen::Vector3d& p = points[i];
          b.finite = b.finite && p.allFinite();
          b.lo = b.lo.cwiseMin(p);
          b.hi = b.hi.cwiseMax(p);
        }
        return b;
      },
      [](Box a, const Box& b) {
        a.lo = a.lo.cwiseMin(b.lo);
        a.hi = a.hi.cwiseMax(b.hi);
        a.finite = a.finite && b.finite;
        return a;
      });
}

}  // namespace

VoxelGrid::VoxelGrid(const std::vector<Eigen::Vector3d>& points, double voxel_size_m) : voxel_size_m_(voxel_size_m) {
  if (!(voxel_size_m > 0) || !std::isfinite(voxel_size_m)) {
    throw Error("VoxelGrid: voxel size must be > 0, got " + std::to_string(voxel_size_m));
  }
  if (points.size() >= (size_t{1} << 32) - 1) throw Error("VoxelGrid: more than 4 billion points");
  voxel_begin_.assign(1, 0);
  if (points.empty()) return;
  const Box box = Bounds(points);
  if (!box.finite) throw Error("VoxelGrid: a point is not finite");
  origin_m_ = box.lo;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::floor((box.hi[a] - box.lo[a]) / voxel_size_m) + 1;
    if (cells > static_cast<double>(kMaxCellsPerAxis)) {
      throw Error("VoxelGrid: the points span " + std::to_string(box.hi[a] - box.lo[a]) + " m along an axis, over " +
                  std::to_string(kMaxCellsPerAxis) + " voxels of " + std::to_string(voxel_size_m) + " m");
    }
    extent_[a] = static_cast<int>(cells);
  }

  std::vector<uint64_t> point_keys;
  SortPoints(points, &point_keys);
  voxel_of_point_.resize(points.size());
  for (size_t k = 0; k < point_order_.size(); ++k) {
    const uint64_t key = point_keys[point_order_[k]];
    if (k == 0 || key != keys_.back()) {
      if (k > 0) voxel_begin_.push_back(static_cast<uint32_t>(k));
      keys_.push_back(key);
    }
    voxel_of_point_[point_order_[k]] = static_cast<uint32_t>(keys_.size() - 1);
  }
  voxel_begin_[0] = 0;
  voxel_begin_.push_back(static_cast<uint32_t>(points.size()));

  moments_.resize(keys_.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, keys_.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3d c = Centre(v);
      VoxelMoments& m = moments_[v];
      for (uint32_t k = voxel_begin_[v]; k < voxel_begin_[v + 1]; ++k) {
        const Eigen::Vector3d d = points[point_order_[k]] - c;
        ++m.count;
        m.sum += d;
        m.sum_sq.noalias() += d * d.transpose();
      }
    }
  });

  if (!dense_columns_.empty()) {
    // First voxel of every column: voxels are in column order.
    std::fill(dense_columns_.begin(), dense_columns_.end(), static_cast<uint32_t>(keys_.size()));
    for (uint32_t v = static_cast<uint32_t>(keys_.size()); v-- > 0;) {
      const uint64_t k = keys_[v];
      dense_columns_[static_cast<size_t>(k >> 42) * extent_.y() + ((k >> 21) & kAxisMask)] = v;
    }
    // Empty columns take the next column's start, so [c], [c + 1] bound column c.
    for (size_t c = dense_columns_.size() - 1; c-- > 0;) {
      dense_columns_[c] = std::min(dense_columns_[c], dense_columns_[c + 1]);
    }
  } else {
    columns_.reserve(keys_.size() / 4 + 16);
    for (uint32_t v = 0; v < keys_.size();) {
      const uint64_t column = keys_[v] >> 21;
      uint32_t end = v + 1;
      while (end < keys_.size() && (keys_[end] >> 21) == column) ++end;
      columns_.emplace(column, std::make_pair(v, end));
      v = end;
    }
  }
}

void VoxelGrid::SortPoints(const std::vector<Eigen::Vector3d>& points, std::vector<uint64_t>* point_keys) {
  const size_t n = points.size();
  point_keys->resize(n);
  const double inv = 1.0 / voxel_size_m_;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3d q = (points[i] - origin_m_) * inv;
      int64_t cell[3];
      for (int a = 0; a < 3; ++a) {
        cell[a] = std::min<int64_t>(static_cast<int64_t>(q[a]), extent_[a] - 1);  // q ≥ 0: truncation is floor
      }
      (*point_keys)[i] = Key(cell[0], cell[1], cell[2]);
    }
  });
  const std::vector<uint64_t>& keys = *point_keys;
  point_order_.resize(n);
  const double columns = static_cast<double>(extent_.x()) * extent_.y();
  if (columns > kMaxDenseColumns) {
    // (key, index) pairs sort into a total order: the same for any thread count.
    std::vector<std::pair<uint64_t, uint32_t>> sorted(n);
    for (size_t i = 0; i < n; ++i) sorted[i] = {keys[i], static_cast<uint32_t>(i)};
    tbb::parallel_sort(sorted.begin(), sorted.end());
    for (size_t k = 0; k < n; ++k) point_order_[k] = sorted[k].second;
    return;
  }
  // Counting sort by column (stable: by index within a column), then each
  // column's points by (z, index).
  dense_columns_.assign(static_cast<size_t>(columns) + 1, 0);
  std::vector<uint32_t> start(static_cast<size_t>(columns) + 1, 0);
  for (size_t i = 0; i < n; ++i) ++start[(keys[i] >> 42) * extent_.y() + ((keys[i] >> 21) & kAxisMask) + 1];
  for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<uint32_t> next(start.begin(), start.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    point_order_[next[(keys[i] >> 42) * extent_.y() + ((keys[i] >> 21) & kAxisMask)]++] = static_cast<uint32_t>(i);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, start.size() - 1, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t c = r.begin(); c != r.end(); ++c) {
      if (start[c + 1] - start[c] < 2) continue;
      std::sort(point_order_.begin() + start[c], point_order_.begin() + start[c + 1], [&](uint32_t a, uint32_t b) {
        return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
      });
    }
  });
}

Eigen::Vector3i VoxelGrid::Cell(size_t v) const {
  const uint64_t k = keys_[v];
  return Eigen::Vector3i(static_cast<int>(k >> 42), static_cast<int>((k >> 21) & kAxisMask),
                         static_cast<int>(k & kAxisMask));
}

Eigen::Vector3d VoxelGrid::Centre(size_t v) const {
  return origin_m_ + (Cell(v).cast<double>() + Eigen::Vector3d::Constant(0.5)) * voxel_size_m_;
}

std::pair<uint32_t, uint32_t> VoxelGrid::HashedColumn(int64_t x, int64_t y) const {
  const auto it = columns_.find(ColumnKey(x, y));
  return it == columns_.end() ? std::make_pair(0u, 0u) : it->second;
}

int64_t VoxelGrid::Find(int64_t x, int64_t y, int64_t z) const {
  if (x < 0 || y < 0 || z < 0 || x >= extent_.x() || y >= extent_.y() || z >= extent_.z()) return -1;
  const auto [first, last] = Column(x, y);
  const uint64_t key = Key(x, y, z);
  const auto it = std::lower_bound(keys_.begin() + first, keys_.begin() + last, key);
  return it != keys_.begin() + last && *it == key ? it - keys_.begin() : -1;
}

}  // namespace forestinv::segment
