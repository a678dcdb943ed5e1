#include "forestinv/trees/spatial_grid.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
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
constexpr uint64_t kKeyMask = (uint64_t{1} << kKeyBits) - 1;
constexpr size_t kGrain = 4096;  // points per task

uint64_t ColumnKey(uint64_t cell_key) { return cell_key >> kKeyBits; }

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
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Cell c = CellOf(points[i]);
      keyed[i] = {Key(c.x, c.y, c.z), static_cast<uint32_t>(i)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  points_.resize(points.size());
  index_.resize(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, keyed.size(), kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      index_[k] = keyed[k].second;
      points_[k] = points[keyed[k].second];
    }
  });
  for (size_t k = 0; k < keyed.size(); ++k) {
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      cell_keys_.push_back(keyed[k].first);
      cell_begin_.push_back(static_cast<uint32_t>(k));
    }
  }
  cell_begin_.push_back(static_cast<uint32_t>(points.size()));
  columns_.reserve(cell_keys_.size());
  for (size_t c = 0; c < cell_keys_.size(); ++c) {
    Range& column = columns_[ColumnKey(cell_keys_[c])];
    if (column.end == 0) column.begin = static_cast<uint32_t>(c);
    column.end = static_cast<uint32_t>(c + 1);
  }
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

SpatialGrid::Cell SpatialGrid::Unpack(uint64_t key) {
  return {static_cast<int64_t>(key >> (2 * kKeyBits)), static_cast<int64_t>((key >> kKeyBits) & kKeyMask),
          static_cast<int64_t>(key & kKeyMask)};
}

SpatialGrid::Range SpatialGrid::ColumnCells(int64_t x, int64_t y, int64_t z_lo, int64_t z_hi) const {
  const auto it = columns_.find(ColumnKey(Key(x, y, 0)));
  if (it == columns_.end() || z_lo > z_hi) return {};
  const auto first = cell_keys_.begin() + it->second.begin;
  const auto last = cell_keys_.begin() + it->second.end;
  const auto lo = std::lower_bound(first, last, Key(x, y, z_lo));
  const auto hi = std::upper_bound(lo, last, Key(x, y, z_hi));
  return {static_cast<uint32_t>(lo - cell_keys_.begin()), static_cast<uint32_t>(hi - cell_keys_.begin())};
}

void SpatialGrid::BoxCells(const Cell& lo, const Cell& hi, std::vector<Range>* cell_runs) const {
  cell_runs->clear();
  const int64_t z_lo = std::max<int64_t>(lo.z, 0), z_hi = std::min(hi.z, extent_.z - 1);
  for (int64_t x = std::max<int64_t>(lo.x, 0); x <= std::min(hi.x, extent_.x - 1); ++x) {
    for (int64_t y = std::max<int64_t>(lo.y, 0); y <= std::min(hi.y, extent_.y - 1); ++y) {
      const Range run = ColumnCells(x, y, z_lo, z_hi);
      if (run.end > run.begin) cell_runs->push_back(run);
    }
  }
}

void SpatialGrid::NeighbourCells(size_t cell, int reach, std::vector<Range>* cell_runs) const {
  const Cell c = Unpack(cell_keys_[cell]);
  BoxCells({c.x - reach, c.y - reach, c.z - reach}, {c.x + reach, c.y + reach, c.z + reach}, cell_runs);
}

void SpatialGrid::CellNeighbourhood(size_t cell, double radius_m, std::vector<Range>* ranges) const {
  ranges->clear();
  if (!(radius_m >= 0)) return;
  // A point anywhere in the cell reaches ceil(r / cell) cells to each side.
  const double reach = std::min(std::ceil(radius_m / cell_size_m_), static_cast<double>(kMaxCells));
  NeighbourCells(cell, static_cast<int>(reach), ranges);
  for (Range& r : *ranges) r = PointsOfCells(r);
}

std::vector<uint32_t> SpatialGrid::RadiusSearch(const Eigen::Vector3d& query, double radius_m) const {
  std::vector<uint32_t> out;
  ForEachWithin(query, radius_m, [&](uint32_t i, double) { out.push_back(i); });
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace forestinv::trees
