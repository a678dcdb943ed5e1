#include "forestinv/trees/spatial_grid.hpp"

#include <tbb/parallel_sort.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {

namespace {

// 21 bits per axis keep the packed key in 64 bits: 2 million cells, i.e. 200 km
// at a 10 cm cell, more than any plot.
constexpr int kKeyBits = 21;
constexpr int64_t kMaxCells = int64_t{1} << kKeyBits;

}  // namespace

SpatialGrid::SpatialGrid(const std::vector<Eigen::Vector3d>& points, double cell_size_m)
    : cell_size_m_(cell_size_m) {
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) {
    throw Error("SpatialGrid: cell size must be > 0 (got " + std::to_string(cell_size_m) + ")");
  }
  if (points.size() >= std::numeric_limits<uint32_t>::max()) {
    throw Error("SpatialGrid: too many points (" + std::to_string(points.size()) + ")");
  }
  if (points.empty()) return;
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    if (!p.allFinite()) throw Error("SpatialGrid: point with a non-finite coordinate");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_m_ = lo;
  const Eigen::Vector3d cells = ((hi - lo) / cell_size_m).array().floor() + 1;
  if (cells.maxCoeff() >= static_cast<double>(kMaxCells)) {
    throw Error("SpatialGrid: points span " + std::to_string(cells.maxCoeff()) +
                " cells along an axis (at most " + std::to_string(kMaxCells - 1) + ")");
  }
  extent_ = {static_cast<int64_t>(cells.x()), static_cast<int64_t>(cells.y()), static_cast<int64_t>(cells.z())};

  // Sorting (key, index) pairs gives one order for any thread count: the pairs are unique.
  std::vector<std::pair<uint64_t, uint32_t>> keyed(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Cell c = CellOf(points[i]);
    keyed[i] = {Key(c.x, c.y, c.z), static_cast<uint32_t>(i)};
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());
  points_.resize(points.size());
  index_.resize(points.size());
  for (size_t k = 0; k < keyed.size(); ++k) {
    index_[k] = keyed[k].second;
    points_[k] = points[keyed[k].second];
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      cell_keys_.push_back(keyed[k].first);
      cell_begin_.push_back(static_cast<uint32_t>(k));
    }
  }
  cell_begin_.push_back(static_cast<uint32_t>(points.size()));
}

SpatialGrid::Cell SpatialGrid::CellOf(const Eigen::Vector3d& p) const {
  // Clamped in floating point first: a far-away query must not overflow the cast.
  const auto axis = [&](double v, double o, int64_t n) {
    const double c = std::floor((v - o) / cell_size_m_);
    return static_cast<int64_t>(std::max(-1.0, std::min(c, static_cast<double>(n))));
  };
  return {axis(p.x(), origin_m_.x(), extent_.x), axis(p.y(), origin_m_.y(), extent_.y),
          axis(p.z(), origin_m_.z(), extent_.z)};
}

uint64_t SpatialGrid::Key(int64_t x, int64_t y, int64_t z) {
  return (static_cast<uint64_t>(x) << (2 * kKeyBits)) | (static_cast<uint64_t>(y) << kKeyBits) |
         static_cast<uint64_t>(z);
}

void SpatialGrid::ColumnRange(int64_t x, int64_t y, int64_t z_lo, int64_t z_hi, uint32_t* begin,
                              uint32_t* end) const {
  *begin = *end = 0;
  if (z_lo > z_hi) return;
  const auto first = std::lower_bound(cell_keys_.begin(), cell_keys_.end(), Key(x, y, z_lo));
  const auto last = std::upper_bound(first, cell_keys_.end(), Key(x, y, z_hi));
  *begin = cell_begin_[first - cell_keys_.begin()];
  *end = cell_begin_[last - cell_keys_.begin()];
}

std::vector<uint32_t> SpatialGrid::RadiusSearch(const Eigen::Vector3d& query, double radius_m) const {
  std::vector<uint32_t> out;
  ForEachWithin(query, radius_m, [&](uint32_t i, double) { out.push_back(i); });
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace forestinv::trees
