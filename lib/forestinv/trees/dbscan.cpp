#include "forestinv/trees/dbscan.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/trees/spatial_grid.hpp"

namespace forestinv::trees {

namespace {

constexpr size_t kGrain = 64;  // cells per task
// Cell side eps/√3, shrunk a hair so that rounding can never put two points of
// one cell farther apart than eps; such cells reach 2 cells to each side.
constexpr double kCellShare = 0.57735026918962576 * (1 - 1e-9);
constexpr int kReach = 2;
constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

// Union-find safe for concurrent Union calls. parent[x] ≤ x always holds, so
// the root of a set is its smallest member and the final partition and roots do
// not depend on the order in which unions happen.
class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(size_t n) : parent_(new std::atomic<uint32_t>[n]) {
    for (size_t i = 0; i < n; ++i) parent_[i].store(static_cast<uint32_t>(i), std::memory_order_relaxed);
  }

  uint32_t Find(uint32_t x) const {
    while (true) {
      uint32_t p = parent_[x].load(std::memory_order_acquire);
      if (p == x) return x;
      const uint32_t gp = parent_[p].load(std::memory_order_acquire);
      // Path halving: pointing x at its grandparent keeps parent[x] ≤ x and only
      // shortens paths, so a lost race is harmless.
      if (gp != p) parent_[x].compare_exchange_weak(p, gp, std::memory_order_acq_rel);
      x = gp;
    }
  }

  void Union(uint32_t a, uint32_t b) {
    while (true) {
      a = Find(a);
      b = Find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      uint32_t expected = a;  // a is still a root only if nobody linked it meanwhile
      if (parent_[a].compare_exchange_strong(expected, b, std::memory_order_acq_rel)) return;
    }
  }

 private:
  std::unique_ptr<std::atomic<uint32_t>[]> parent_;
};

// Runs per_cell(cell, runs) over every cell of the grid, in parallel; runs()
// returns the cell runs around the cell, looked up on first use (many cells
// need no neighbours in a pass, and the lookups are most of the cost).
template <class PerCell>
void ForEachCell(const SpatialGrid& grid, PerCell&& per_cell) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.num_cells(), kGrain), [&](const tbb::blocked_range<size_t>& r) {
    std::vector<SpatialGrid::Range> runs;
    for (size_t cell = r.begin(); cell < r.end(); ++cell) {
      bool looked_up = false;
      const auto get_runs = [&]() -> const std::vector<SpatialGrid::Range>& {
        if (!looked_up) grid.NeighbourCells(cell, kReach, &runs);
        looked_up = true;
        return runs;
      };
      per_cell(cell, get_runs);
    }
  });
}

}  // namespace

DbscanResult Dbscan(const std::vector<Eigen::Vector3d>& points, double eps_m, int min_points) {
  if (!(eps_m > 0)) throw Error("Dbscan: eps_m must be > 0 (got " + std::to_string(eps_m) + ")");
  if (min_points < 1) throw Error("Dbscan: min_points must be >= 1 (got " + std::to_string(min_points) + ")");
  const SpatialGrid grid(points, eps_m * kCellShare);
  const size_t n = points.size();
  const std::vector<uint32_t>& order = grid.order();
  const double eps2 = eps_m * eps_m;
  DbscanResult out;
  out.labels.assign(n, DbscanResult::kNoise);
  out.core.assign(n, 0);

  // 1. Core points. A cell holding min_points points is all core; elsewhere the
  // count stops at min_points.
  ForEachCell(grid, [&](size_t cell, const auto& get_runs) {
    const SpatialGrid::Range own = grid.CellPoints(cell);
    if (own.end - own.begin >= static_cast<uint32_t>(min_points)) {
      for (uint32_t k = own.begin; k < own.end; ++k) out.core[order[k]] = 1;
      return;
    }
    const auto& runs = get_runs();
    for (uint32_t k = own.begin; k < own.end; ++k) {
      const Eigen::Vector3d& p = grid.sorted_point(k);
      int count = 0;
      for (const auto& run : runs) {
        const SpatialGrid::Range pts = grid.PointsOfCells(run);
        for (uint32_t q = pts.begin; q < pts.end && count < min_points; ++q) {
          count += (grid.sorted_point(q) - p).squaredNorm() <= eps2;
        }
        if (count >= min_points) break;
      }
      out.core[order[k]] = count >= min_points ? 1 : 0;
    }
  });

  // 2. Core partition. The core points of a cell are one set (all within eps of
  // each other); two cells join when one core pair is within eps, which is only
  // searched for while they are still apart. Each pair of cells is seen from the
  // lower-numbered one.
  ConcurrentUnionFind sets(n);
  std::vector<uint32_t> first_core(grid.num_cells(), kNone);  // position of a cell's first core point
  ForEachCell(grid, [&](size_t cell, const auto&) {
    const SpatialGrid::Range own = grid.CellPoints(cell);
    for (uint32_t k = own.begin; k < own.end; ++k) {
      if (!out.core[order[k]]) continue;
      if (first_core[cell] == kNone) {
        first_core[cell] = k;
      } else {
        sets.Union(order[first_core[cell]], order[k]);
      }
    }
  });
  ForEachCell(grid, [&](size_t cell, const auto& get_runs) {
    if (first_core[cell] == kNone) return;
    const SpatialGrid::Range own = grid.CellPoints(cell);
    for (const auto& run : get_runs()) {
      for (uint32_t other = std::max<uint32_t>(run.begin, static_cast<uint32_t>(cell) + 1); other < run.end;
           ++other) {
        if (first_core[other] == kNone) continue;
        if (sets.Find(order[first_core[cell]]) == sets.Find(order[first_core[other]])) continue;
        const SpatialGrid::Range theirs = grid.CellPoints(other);
        bool joined = false;
        for (uint32_t a = own.begin; a < own.end && !joined; ++a) {
          if (!out.core[order[a]]) continue;
          for (uint32_t b = theirs.begin; b < theirs.end; ++b) {
            if (out.core[order[b]] && (grid.sorted_point(a) - grid.sorted_point(b)).squaredNorm() <= eps2) {
              sets.Union(order[a], order[b]);
              joined = true;
              break;
            }
          }
        }
      }
    }
  });

  // 3. Number clusters by their root (= smallest core index), in ascending order.
  std::vector<int32_t> root_label(n, DbscanResult::kNoise);
  for (size_t i = 0; i < n; ++i) {
    if (out.core[i] && sets.Find(static_cast<uint32_t>(i)) == i) root_label[i] = out.num_clusters++;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      if (out.core[i]) out.labels[i] = root_label[sets.Find(static_cast<uint32_t>(i))];
    }
  });

  // 4. Border points join their nearest core neighbour's cluster (ties: smaller index).
  ForEachCell(grid, [&](size_t cell, const auto& get_runs) {
    const SpatialGrid::Range own = grid.CellPoints(cell);
    for (uint32_t k = own.begin; k < own.end; ++k) {
      const uint32_t i = order[k];
      if (out.core[i]) continue;
      const auto& runs = get_runs();
      double best_d2 = std::numeric_limits<double>::infinity();
      uint32_t best = kNone;
      for (const auto& run : runs) {
        const SpatialGrid::Range pts = grid.PointsOfCells(run);
        for (uint32_t q = pts.begin; q < pts.end; ++q) {
          const uint32_t j = order[q];
          if (!out.core[j]) continue;
          const double d2 = (grid.sorted_point(q) - grid.sorted_point(k)).squaredNorm();
          if (d2 <= eps2 && (d2 < best_d2 || (d2 == best_d2 && j < best))) {
            best_d2 = d2;
            best = j;
          }
        }
      }
      if (best != kNone) out.labels[i] = out.labels[best];
    }
  });

  for (size_t i = 0; i < n; ++i) {
    if (out.core[i]) {
      ++out.num_core;
    } else if (out.labels[i] != DbscanResult::kNoise) {
      ++out.num_border;
    } else {
      ++out.num_noise;
    }
  }
  return out;
}

}  // namespace forestinv::trees
