#pragma once
// Voxel grids for the odometry: the centroid downsampling of a scan before
// registration (averaging a voxel's points also averages their range noise),
// and the output map, which keeps one point per voxel with its fields (the
// nearest observation, or the first), so it stops growing once an area is mapped.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/core/chunked_vector.hpp"
#include "forestinv/core/huge_page_array.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/odometry/cube_budget.hpp"

namespace forestinv::odometry {

// Packs a voxel's integer coordinates (each within ±2^20 voxels of the origin) into one key.
uint64_t VoxelKey(const Eigen::Vector3d& p, double voxel_m);
// The voxel's integer coordinates back from its key: floor(p / voxel_m) per axis.
Eigen::Vector3i VoxelOfKey(uint64_t key);

// The centroid of each occupied voxel, ordered by voxel key: the result does
// not depend on hashing, only on the points.
std::vector<Eigen::Vector3d> VoxelCentroids(const std::vector<Eigen::Vector3d>& points, double voxel_m);

// The output map: one point per voxel of voxel_m, the first added (or, with
// ranges, the one measured from nearest), with its
// intensity and scan index.
class VoxelMap {
 public:
  // With cube_points > 0, a cube of cube_m admits at most that many voxels
  // (CubeBudget): a point that would open a voxel in a full cube is left out.
  explicit VoxelMap(double voxel_m, double cube_m = 0.5, uint32_t cube_points = 0);
  // Adds points (world frame) from scan `scan_index`; intensity may be empty.
  // With `ranges` (one per point, its distance from the sensor), a point
  // replaces its voxel's earlier one when it was measured from nearer: the
  // map keeps each voxel's closest observation instead of its first.
  // `time_s` (each point's time, seconds from its scan's stamp) and `ring`
  // (its laser ring or Livox line) are kept with the voxel's point.
  void Add(const std::vector<Eigen::Vector3d>& points_world, const std::vector<double>& intensity,
           uint32_t scan_index, const std::vector<float>* ranges = nullptr, const std::vector<float>* time_s = nullptr,
           const std::vector<uint16_t>* ring = nullptr);
  size_t size() const { return xyz_.size(); }
  // Points left out because their voxel's cube was full (cube_points).
  uint64_t refused() const { return budget_.refused(); }
  // How many points fell into the voxel of point k (every scan's, the kept
  // one's included).
  uint32_t hits(size_t k) const { return obs_[k].hits; }
  // Points in the order they entered, with fields "intensity" (float32),
  // "scan_index" (uint32), "gps_time" (float64: the scan's stamp from
  // scan_stamps_ns, indexed by scan index, plus the point's time; when the
  // points came with times and the stamps are given) and "ring" (uint16, when
  // they came with rings). With min_hit_fraction > 0, a voxel hit fewer times
  // than that fraction of the most-hit voxel among its 26 neighbours is left
  // out: the thin shell of range noise either side of a surface, which over
  // repeated passes fills voxels the surface itself does not cross. *dropped
  // (when given) gets how many were left out.
  PointCloud ToCloud(double min_hit_fraction = 0, size_t* dropped = nullptr,
                     const std::vector<int64_t>* scan_stamps_ns = nullptr) const;

 private:
  // Open addressing over the voxel keys, each slot holding key + 1 (VoxelKey
  // uses 63 bits) so that a zeroed table is empty: the map's millions of
  // voxels without a heap node each, as std::unordered_map would allocate.
  static constexpr uint64_t kEmpty = 0;
  // The key's slot; *added is true when the key was new (its point index is
  // then to be set). With `p`, kRefused and nothing added when the key is new
  // and the budget refuses p a voxel.
  static constexpr size_t kRefused = ~size_t{0};
  size_t InsertKey(uint64_t key, bool* added, const Eigen::Vector3d* p = nullptr);
  // The key's first slot to probe: Fibonacci hashing (the product's top
  // bits) spreads the packed x|y|z keys.
  size_t Home(uint64_t key) const { return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits_)); }
  // Per point, the hits of the most-hit of its voxel's 26 neighbours (0 when none is occupied).
  std::vector<uint32_t> MostHitNeighbourHits() const;
  void Grow();

  double voxel_m_;
  int bits_ = 16;  // slots_.size() == 2^bits_
  // On huge pages, zeroed by the kernel: each doubling of a 60 s survey's
  // table faulted in and filled up to ~200 MB of 4 KB pages (scans of 30-240 ms).
  HugePageArray<uint64_t> slots_;
  HugePageArray<uint32_t> slot_point_;  // per slot: index into xyz_ of its voxel's point
  size_t used_ = 0;
  CubeBudget budget_;
  // Per point, together (one cache line per update): its distance from the
  // sensor when measured (with ranges; else 0) and its voxel's hits.
  struct Observations {
    float range = 0;
    uint32_t hits = 1;
  };
  // In chunks: a survey's map grows to millions of points, and a vector's
  // doubling copied all of them at once (scans of 100-240 ms on a 60 s
  // survey, the old and new buffers both held meanwhile).
  ChunkedVector<Observations> obs_;
  // In float: 12 bytes a voxel less over millions (a 10-minute survey's
  // 4.9M: peak memory 0.86 -> 0.80 GB), and fine enough for a 5 cm map: a
  // float's step is 8 µm at 100 m from the map's origin, 61 µm at 1 km, 1 mm
  // at 16 km.
  ChunkedVector<Eigen::Vector3f> xyz_;
  ChunkedVector<float> intensity_;
  ChunkedVector<uint32_t> scan_index_;
  // Seconds from the scan's stamp (a float's step is 7 ns within a 0.1 s
  // sweep) and ring; filled once any Add brought them (zeros before).
  ChunkedVector<float> time_;
  ChunkedVector<uint16_t> ring_;
  bool has_time_ = false, has_ring_ = false;
};

}  // namespace forestinv::odometry
