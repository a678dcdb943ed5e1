#include "forestinv/odometry/voxel_grid.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

uint64_t VoxelKey(const Eigen::Vector3d& p, double voxel_m) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const int64_t v = static_cast<int64_t>(std::floor(p[a] / voxel_m)) + kOffset;
    if (v < 0 || v > kMask) throw Error("odometry: a point lies too far from the origin for the voxel grid");
    key = (key << 21) | static_cast<uint64_t>(v);
  }
  return key;
}

Eigen::Vector3i VoxelOfKey(uint64_t key) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  Eigen::Vector3i v;
  for (int a = 2; a >= 0; --a, key >>= 21) v[a] = static_cast<int>(static_cast<int64_t>(key & kMask) - kOffset);
  return v;
}

namespace {

// Sorts (key, index) pairs by key, ties in input order (a stable LSD radix
// sort, 8 bits per pass; passes over a byte all keys share are skipped): for
// pairs that start in index order, the same order as std::sort on the pairs,
// several times faster on a scan's or a submap's keys.
void RadixSortByKey(std::vector<std::pair<uint64_t, uint32_t>>* keyed) {
  const size_t n = keyed->size();
  if (n < 2) return;
  uint64_t differ = 0;
  const uint64_t first = (*keyed)[0].first;
  for (const auto& k : *keyed) differ |= k.first ^ first;
  std::vector<std::pair<uint64_t, uint32_t>> buffer(n);
  std::vector<std::pair<uint64_t, uint32_t>>* from = keyed;
  std::vector<std::pair<uint64_t, uint32_t>>* to = &buffer;
  for (int shift = 0; shift < 64; shift += 8) {
    if (((differ >> shift) & 0xFF) == 0) continue;
    size_t count[257] = {};
    for (const auto& k : *from) ++count[((k.first >> shift) & 0xFF) + 1];
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (const auto& k : *from) (*to)[count[(k.first >> shift) & 0xFF]++] = k;
    std::swap(from, to);
  }
  if (from != keyed) keyed->swap(buffer);
}

// Bits needed for values 0..v.
int BitsFor(uint64_t v) { return v == 0 ? 0 : 64 - __builtin_clzll(v); }

// Repacks VoxelKeys with each axis relative to its smallest value and as few
// bits as its span needs: the same order and the same equal keys, in fewer
// bytes (a scan's ~30 bits instead of 63), so the radix sort makes fewer passes.
void CompactKeys(std::vector<std::pair<uint64_t, uint32_t>>* keyed) {
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  uint64_t lo[3] = {kMask, kMask, kMask}, hi[3] = {0, 0, 0};
  for (const auto& k : *keyed) {
    for (int a = 0; a < 3; ++a) {
      const uint64_t v = (k.first >> (21 * (2 - a))) & kMask;
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  }
  const int bits_y = BitsFor(hi[1] - lo[1]), bits_z = BitsFor(hi[2] - lo[2]);
  for (auto& k : *keyed) {
    const uint64_t x = (k.first >> 42) - lo[0], y = ((k.first >> 21) & kMask) - lo[1], z = (k.first & kMask) - lo[2];
    k.first = (x << (bits_y + bits_z)) | (y << bits_z) | z;
  }
}

}  // namespace

std::vector<Eigen::Vector3d> VoxelCentroids(const std::vector<Eigen::Vector3d>& points, double voxel_m) {
  // Keys and sums on every thread (a keyframe cloud's 200k points closed
  // while the other core waited); each voxel's sum still runs over its points
  // in their order, so the result is the same on any thread count.
  const size_t n = points.size();
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) keyed[i] = {VoxelKey(points[i], voxel_m), static_cast<uint32_t>(i)};
  });
  CompactKeys(&keyed);
  RadixSortByKey(&keyed);
  std::vector<uint32_t> starts;  // where each voxel's run of keys starts, then the end
  for (size_t i = 0; i < n; ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) starts.push_back(static_cast<uint32_t>(i));
  }
  starts.push_back(static_cast<uint32_t>(n));
  const size_t voxels = starts.size() - 1;
  std::vector<Eigen::Vector3d> out(voxels);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, voxels, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (uint32_t j = starts[v]; j < starts[v + 1]; ++j) sum += points[keyed[j].second];
      out[v] = sum / static_cast<double>(starts[v + 1] - starts[v]);
    }
  });
  return out;
}

VoxelMap::VoxelMap(double voxel_m, double cube_m, uint32_t cube_points)
    : voxel_m_(voxel_m), slots_(size_t{1} << bits_), slot_point_(size_t{1} << bits_), budget_(cube_m, cube_points) {
  if (!(voxel_m > 0)) throw Error("odometry: output voxel size must be > 0");
}

size_t VoxelMap::InsertKey(uint64_t key, bool* added, const Eigen::Vector3d* p) {
  const size_t mask = slots_.size() - 1;
  const uint64_t stored = key + 1;
  for (size_t s = Home(key);; s = (s + 1) & mask) {
    if (slots_[s] == stored) {
      *added = false;
      return s;
    }
    if (slots_[s] == kEmpty) {
      if (p != nullptr && budget_.enabled() && !budget_.Admit(p->cast<float>())) return kRefused;
      slots_[s] = stored;
      ++used_;
      *added = true;
      return s;
    }
  }
}

void VoxelMap::Grow() {
  HugePageArray<uint64_t> old(slots_.size() * 2);
  HugePageArray<uint32_t> old_point(slots_.size() * 2);
  old.swap(slots_);
  old_point.swap(slot_point_);
  ++bits_;
  const size_t used = used_;
  // A key's home is the top bits of its hash, so the old table's first half
  // moves to the new one's first half (bar keys whose probe run wrapped
  // around): each half on its own thread, each placing only what stays
  // inside its half, the rest placed after. The table holds the same keys;
  // where exactly does not matter (every answer looks keys up, or sorts them:
  // MostHitNeighbourHits). Growing on one thread took 17-73 ms at a time
  // while the other waited.
  const size_t old_half = old.size() / 2, new_half = slots_.size() / 2;
  std::vector<size_t> spilled[2];
  tbb::parallel_for(0, 2, [&](int part) {
    const size_t begin = static_cast<size_t>(part) * new_half, end = begin + new_half;
    for (size_t s = static_cast<size_t>(part) * old_half, last = s + old_half; s < last; ++s) {
      if (old[s] == kEmpty) continue;
      size_t t = Home(old[s] - 1);
      if (t < begin || t >= end) {
        spilled[part].push_back(s);
        continue;
      }
      while (t < end && slots_[t] != kEmpty) ++t;
      if (t == end) {
        spilled[part].push_back(s);
        continue;
      }
      slots_[t] = old[s];
      slot_point_[t] = old_point[s];
    }
  });
  used_ = used - spilled[0].size() - spilled[1].size();
  for (const auto& part : spilled) {
    for (const size_t s : part) {
      bool added = false;
      slot_point_[InsertKey(old[s] - 1, &added)] = old_point[s];
    }
  }
}

void VoxelMap::Add(const std::vector<Eigen::Vector3d>& points_world, const std::vector<double>& intensity,
                   uint32_t scan_index, const std::vector<float>* ranges, const std::vector<float>* time_s,
                   const std::vector<uint16_t>* ring) {
  const size_t n = points_world.size();
  // The first times or rings: every point before them gets zeros.
  if (time_s != nullptr && !has_time_) {
    has_time_ = true;
    while (time_.size() < xyz_.size()) time_.push_back(0.0f);
  }
  if (ring != nullptr && !has_ring_) {
    has_ring_ = true;
    while (ring_.size() < xyz_.size()) ring_.push_back(0);
  }
  // Room for every point first, so the slots stay put while the loop below
  // looks ahead into them. At most three quarters full: a hit's probe run
  // stays within its first cache line or two (8 slots a line), and the table
  // is half the size of a half-full one for up to 1.5x as many voxels.
  while (4 * (used_ + n) > 3 * slots_.size()) Grow();
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = VoxelKey(points_world[i], voxel_m_);
  // The map is far larger than the cache: the slots of the points a little
  // ahead are fetched while this one is placed, and, nearer ahead, the
  // observations of the voxel found in its home slot.
  constexpr size_t kSlotsAhead = 16, kPointsAhead = 8;
  for (size_t i = 0; i < n; ++i) {
    if (i + kSlotsAhead < n) {
      const size_t h = Home(keys[i + kSlotsAhead]);
      __builtin_prefetch(&slots_[h]);
      __builtin_prefetch(&slot_point_[h]);
    }
    if (i + kPointsAhead < n) {
      const size_t h = Home(keys[i + kPointsAhead]);
      if (slots_[h] == keys[i + kPointsAhead] + 1) {
        const uint32_t k = slot_point_[h];
        __builtin_prefetch(&obs_[k]);
        __builtin_prefetch(&xyz_[k]);
      }
    }
    bool added = false;
    const size_t slot = InsertKey(keys[i], &added, &points_world[i]);
    if (slot == kRefused) continue;
    const float intensity_i = intensity.empty() ? 0.0f : static_cast<float>(intensity[i]);
    if (added) {
      slot_point_[slot] = static_cast<uint32_t>(xyz_.size());
      xyz_.push_back(points_world[i].cast<float>());
      intensity_.push_back(intensity_i);
      scan_index_.push_back(scan_index);
      obs_.push_back({ranges != nullptr ? (*ranges)[i] : 0.0f, 1});
      if (has_time_) time_.push_back(time_s != nullptr ? (*time_s)[i] : 0.0f);
      if (has_ring_) ring_.push_back(ring != nullptr ? (*ring)[i] : uint16_t{0});
      continue;
    }
    const uint32_t k = slot_point_[slot];
    Observations& o = obs_[k];
    if (o.hits < std::numeric_limits<uint32_t>::max()) ++o.hits;
    if (ranges != nullptr && (*ranges)[i] < o.range) {
      xyz_[k] = points_world[i].cast<float>();
      intensity_[k] = intensity_i;
      scan_index_[k] = scan_index;
      o.range = (*ranges)[i];
      if (has_time_) time_[k] = time_s != nullptr ? (*time_s)[i] : 0.0f;
      if (has_ring_) ring_[k] = ring != nullptr ? (*ring)[i] : uint16_t{0};
    }
  }
}

std::vector<uint32_t> VoxelMap::MostHitNeighbourHits() const {
  // The voxels sorted by key (x, then y, then z): for one (dx, dy) the keys
  // of the neighbours at dz = -1..1 are a run of the sorted keys that moves
  // forward as the voxel does, so nine forward walks over the sorted array
  // find every neighbour (a hash lookup per neighbour was 26 cache misses).
  const size_t n = xyz_.size();
  // Each voxel's key from the table (its point, in float, could round across
  // a voxel's face), then in key order (keys are unique: any start order
  // sorts the same).
  std::vector<std::pair<uint64_t, uint32_t>> sorted;
  sorted.reserve(n);
  for (size_t slot = 0; slot < slots_.size(); ++slot) {
    if (slots_[slot] != kEmpty) sorted.emplace_back(slots_[slot] - 1, slot_point_[slot]);
  }
  RadixSortByKey(&sorted);
  constexpr uint64_t kY = uint64_t{1} << 21, kX = uint64_t{1} << 42;
  // The hits in key order too, and the answers first in key order: the walks
  // then read and write side by side (reading each neighbour's hits through
  // its point index was a cache miss per neighbour).
  std::vector<uint32_t> hits(n), best_sorted(n, 0);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) hits[i] = obs_[sorted[i].second].hits;
  });
  // Read-only walks over chunks, each writing its own points: the same result on any thread count.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const uint64_t offset = static_cast<uint64_t>(dx) * kX + static_cast<uint64_t>(dy) * kY;  // mod 2^64
        const auto lowest = [&](size_t i) { return sorted[i].first + offset - 1; };
        size_t j = static_cast<size_t>(
            std::lower_bound(sorted.begin(), sorted.end(), lowest(r.begin()),
                             [](const std::pair<uint64_t, uint32_t>& e, uint64_t key) { return e.first < key; }) -
            sorted.begin());
        for (size_t i = r.begin(); i != r.end(); ++i) {
          // Beyond the packing's x range there is no neighbour (and the key would wrap).
          const int64_t x = static_cast<int64_t>(sorted[i].first >> 42) + dx;
          if (x < 0 || x >= (int64_t{1} << 21)) continue;
          const uint64_t lo = lowest(i), hi = lo + 2;
          while (j < n && sorted[j].first < lo) ++j;
          const Eigen::Vector3i v = VoxelOfKey(sorted[i].first);
          uint32_t& best = best_sorted[i];
          for (size_t m = j; m < n && sorted[m].first <= hi; ++m) {
            // A run can cross a packing edge (z wrapping into y): only true neighbours count.
            if (m == i || (VoxelOfKey(sorted[m].first) - v).cwiseAbs().maxCoeff() > 1) continue;
            best = std::max(best, hits[m]);
          }
        }
      }
    }
  });
  std::vector<uint32_t> most(n);  // per point
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) most[sorted[i].second] = best_sorted[i];
  });
  return most;
}

PointCloud VoxelMap::ToCloud(double min_hit_fraction, size_t* dropped,
                             const std::vector<int64_t>* scan_stamps_ns) const {
  std::vector<uint8_t> keep(xyz_.size(), 1);
  if (min_hit_fraction > 0) {
    const std::vector<uint32_t> most = MostHitNeighbourHits();
    for (size_t k = 0; k < xyz_.size(); ++k) keep[k] = obs_[k].hits >= min_hit_fraction * most[k];
  }
  // Copied block by block on both threads, each block's points to where the
  // blocks before it end: the same cloud, in the order the points entered.
  constexpr size_t kBlock = 65536;
  const size_t n = xyz_.size(), blocks = (n + kBlock - 1) / kBlock;
  std::vector<size_t> start(blocks + 1, 0);
  for (size_t b = 0; b < blocks; ++b) {
    const auto first = keep.begin() + static_cast<std::ptrdiff_t>(b * kBlock);
    const auto last = keep.begin() + static_cast<std::ptrdiff_t>(std::min(n, (b + 1) * kBlock));
    start[b + 1] = start[b] + static_cast<size_t>(std::count(first, last, uint8_t{1}));
  }
  const size_t kept = start[blocks];
  PointCloud cloud;
  auto& intensity = cloud.AddField("intensity", FieldType::kFloat32);
  auto& scan = cloud.AddField("scan_index", FieldType::kUInt32);
  const bool with_time = has_time_ && scan_stamps_ns != nullptr;
  std::vector<double>* time = with_time ? &cloud.AddField("gps_time", FieldType::kFloat64) : nullptr;
  std::vector<double>* ring = has_ring_ ? &cloud.AddField("ring", FieldType::kUInt16) : nullptr;
  cloud.xyz.resize(kept);
  intensity.resize(kept);
  scan.resize(kept);
  if (time != nullptr) time->resize(kept);
  if (ring != nullptr) ring->resize(kept);
  std::vector<double> stamps_s;  // each scan's stamp in seconds
  if (with_time) {
    for (const int64_t ns : *scan_stamps_ns) stamps_s.push_back(static_cast<double>(ns) * 1e-9);
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t b = r.begin(); b != r.end(); ++b) {
      size_t at = start[b];
      for (size_t k = b * kBlock; k < std::min(n, (b + 1) * kBlock); ++k) {
        if (!keep[k]) continue;
        cloud.xyz[at] = xyz_[k].cast<double>();
        intensity[at] = intensity_[k];
        scan[at] = scan_index_[k];
        if (time != nullptr) {
          const uint32_t si = scan_index_[k];
          (*time)[at] = (si < stamps_s.size() ? stamps_s[si] : 0.0) + static_cast<double>(time_[k]);
        }
        if (ring != nullptr) (*ring)[at] = ring_[k];
        ++at;
      }
    }
  });
  if (dropped != nullptr) *dropped = n - kept;
  return cloud;
}

}  // namespace forestinv::odometry
