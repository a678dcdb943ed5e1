#include "forestinv/trees/dbscan.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <limits>
#include <memory>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {

namespace {

constexpr size_t kGrain = 512;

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

}  // namespace

DbscanResult Dbscan(const std::vector<Eigen::Vector3d>& points, double eps_m, int min_points) {
  if (!(eps_m > 0)) throw Error("Dbscan: eps_m must be > 0 (got " + std::to_string(eps_m) + ")");
  const SpatialGrid grid(points, eps_m);
  return Dbscan(grid, points, eps_m, min_points);
}

DbscanResult Dbscan(const SpatialGrid& grid, const std::vector<Eigen::Vector3d>& points, double eps_m,
                    int min_points) {
  if (!(eps_m > 0)) throw Error("Dbscan: eps_m must be > 0 (got " + std::to_string(eps_m) + ")");
  if (min_points < 1) throw Error("Dbscan: min_points must be >= 1 (got " + std::to_string(min_points) + ")");
  if (grid.size() != points.size()) throw Error("Dbscan: the grid was built over other points");
  const size_t n = points.size();
  const std::vector<uint32_t>& order = grid.order();
  DbscanResult out;
  out.labels.assign(n, DbscanResult::kNoise);
  out.core.assign(n, 0);

  // 1. Core points: counting stops at min_points, most queries on a dense stem end early.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const uint32_t i = order[k];
      int count = 0;
      grid.ForEachWithin(points[i], eps_m, [&](uint32_t, double) { return ++count < min_points; });
      out.core[i] = count >= min_points ? 1 : 0;
    }
  });

  // 2. Core partition: each core-core pair within eps is united once (from its smaller index).
  ConcurrentUnionFind sets(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const uint32_t i = order[k];
      if (!out.core[i]) continue;
      grid.ForEachWithin(points[i], eps_m, [&](uint32_t j, double) {
        if (j > i && out.core[j]) sets.Union(i, j);
      });
    }
  });

  // 3. Number clusters by their root (= smallest core index), in ascending order.
  std::vector<int32_t> root_label(n, DbscanResult::kNoise);
  for (size_t i = 0; i < n; ++i) {
    if (out.core[i] && sets.Find(static_cast<uint32_t>(i)) == i) root_label[i] = out.num_clusters++;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      if (out.core[i]) out.labels[i] = root_label[sets.Find(static_cast<uint32_t>(i))];
    }
  });

  // 4. Border points join their nearest core neighbour's cluster (ties: smaller index).
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      const uint32_t i = order[k];
      if (out.core[i]) continue;
      double best_d2 = std::numeric_limits<double>::infinity();
      uint32_t best = std::numeric_limits<uint32_t>::max();
      grid.ForEachWithin(points[i], eps_m, [&](uint32_t j, double d2) {
        if (!out.core[j]) return;
        if (d2 < best_d2 || (d2 == best_d2 && j < best)) {
          best_d2 = d2;
          best = j;
        }
      });
      if (best != std::numeric_limits<uint32_t>::max()) out.labels[i] = out.labels[best];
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
