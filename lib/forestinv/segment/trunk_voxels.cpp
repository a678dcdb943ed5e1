#include "forestinv/segment/trunk_voxels.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace forestinv::segment {

namespace {

// Union–find over voxel numbers; the root of a set is its smallest member, so
// the partition and its labels depend only on the input.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) {
    for (size_t i = 0; i < n; ++i) parent_[i] = static_cast<uint32_t>(i);
  }
  uint32_t Find(uint32_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void Join(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (a < b) {
      parent_[b] = a;
    } else {
      parent_[a] = b;
    }
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace

TrunkVoxels FindTrunkVoxels(const VoxelGrid& grid, const std::vector<uint8_t>& bark,
                            const std::vector<float>& voxel_height_m, const config::SegmentOptions& options) {
  const size_t nv = grid.num_voxels();
  TrunkVoxels out;
  out.is_trunk.assign(nv, 0);
  std::vector<uint8_t> seed(nv, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const double h = voxel_height_m[v];
      seed[v] = h >= options.trunk_min_height_m && h <= options.trunk_max_height_m && (bark[v] & kBarkSeed);
    }
  });

  // Pieces: seeds joined across gaps of up to one voxel (a sparse scan leaves
  // empty voxels on a stem).
  DisjointSets sets(nv);
  for (size_t v = 0; v < nv; ++v) {
    if (!seed[v]) continue;
    ++out.seed_voxels;
    grid.ForEachNeighbour(v, 2, 8, [&](size_t u) {
      if (u > v && seed[u]) sets.Join(static_cast<uint32_t>(v), static_cast<uint32_t>(u));
    });
  }
  struct Piece {
    float h_lo = INFINITY, h_hi = -INFINITY;
    uint32_t points = 0;
  };
  std::vector<Piece> piece(nv);
  for (size_t v = 0; v < nv; ++v) {
    if (!seed[v]) continue;
    Piece& p = piece[sets.Find(static_cast<uint32_t>(v))];
    if (p.points == 0) ++out.pieces;
    p.h_lo = std::min(p.h_lo, voxel_height_m[v]);
    p.h_hi = std::max(p.h_hi, voxel_height_m[v]);
    p.points += grid.voxel_begin(v + 1) - grid.voxel_begin(v);
  }
  std::vector<uint32_t> frontier;
  for (size_t v = 0; v < nv; ++v) {
    if (!seed[v]) continue;
    const uint32_t root = sets.Find(static_cast<uint32_t>(v));
    const Piece& p = piece[root];
    const bool keep = p.h_hi - p.h_lo >= options.trunk_min_span_m &&
                      p.points >= static_cast<uint32_t>(options.trunk_min_points);
    if (root == v && keep) ++out.pieces_kept;
    if (keep) {
      out.is_trunk[v] = 1;
      frontier.push_back(static_cast<uint32_t>(v));
    }
  }

  // Growing, one layer of voxels at a time (a layer is decided from the previous
  // one only, so the order of the frontier does not matter).
  const double grow_lo = options.ground_max_height_m;
  const double grow_hi = options.trunk_max_height_m + options.trunk_grow_above_m;
  for (int step = 0; step < options.trunk_grow_steps && !frontier.empty(); ++step) {
    std::vector<uint32_t> next;
    for (uint32_t v : frontier) {
      grid.ForEachNeighbour(v, 1, 3, [&](size_t u) {
        if (out.is_trunk[u]) return;
        const double h = voxel_height_m[u];
        if (!(h >= grow_lo && h <= grow_hi)) return;
        if (bark[u] & kBarkGrow) next.push_back(static_cast<uint32_t>(u));
      });
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    for (uint32_t u : next) out.is_trunk[u] = 1;
    out.grown_voxels += next.size();
    frontier.swap(next);
  }
  return out;
}

}  // namespace forestinv::segment
