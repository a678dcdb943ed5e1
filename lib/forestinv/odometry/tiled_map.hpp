#pragma once
// The odometry's registration map: incremental k-d trees (ikd_tree.hpp), one
// per square tile of the ground plane (x, y), so that a scan's insertions —
// serial in one tree, and as long as its registration on a dense scanner —
// run on every core, a tile per task, and each search walks a smaller tree.
//
// The answers are a single tree's: a k-nearest search starts in the query's
// tile and goes on into the neighbouring tiles only while their edge is nearer
// than the k-th point found (usually it is not: the nearest map points are
// centimetres away, the tile's edge metres); a downsampled insertion keeps one
// point per voxel as one tree would (tile_m is a multiple of the voxel, so a
// voxel lies in one tile). Each tile's changes come in the order of the
// caller's points, so the map — and every answer — depends only on the calls,
// not on the number of threads.
//
// Queries are const and may run in parallel with each other, not with changes.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "forestinv/odometry/ikd_tree.hpp"

namespace forestinv::odometry {

class TiledMap {
 public:
  // tile_m > 0: the tiles' side (m).
  explicit TiledMap(double tile_m, IkdTreeOptions options = {});

  // IkdTree::InsertDownsampled over the tiles. With `admit_new` the tiles are
  // filled one after the other (the callback need not be thread-safe);
  // without it, in parallel.
  size_t InsertDownsampled(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags,
                           double voxel_m, const std::function<bool(const Eigen::Vector3f&)>& admit_new = {});
  // Deletes every point inside `box`; returns how many were deleted.
  size_t DeleteBox(const IkdBox& box);

  // The k nearest points to `query` within max_distance_m, nearest first, as
  // IkdTree::KNearest on one tree holding every tile's points.
  void KNearest(const Eigen::Vector3f& query, int k, std::vector<IkdNeighbour>* out,
                float max_distance_m = std::numeric_limits<float>::infinity()) const;

  // KNearest for each query (outs[i] for queries[i]), the walks in the
  // queries' own tiles interleaved (IkdTree::KNearestInterleaved).
  void KNearestBatch(const std::vector<Eigen::Vector3f>& queries, int k, std::vector<std::vector<IkdNeighbour>>* outs,
                     float max_distance_m = std::numeric_limits<float>::infinity()) const;

  // Points not deleted, over all tiles.
  size_t size() const { return size_; }
  size_t num_tiles() const { return tiles_.size(); }
  // Every point not deleted (squared_distance_m2 is 0), tile by tile in key order.
  std::vector<IkdNeighbour> Points() const;

 private:
  static uint64_t Key(int32_t tx, int32_t ty);
  static std::pair<int32_t, int32_t> TileOfKey(uint64_t key);
  // The tile index of coordinate v (m) along x or y, and the coordinate (m)
  // of tile i's lower edge: every tile's edges are computed by Edge, so a
  // point's tile holds it exactly.
  int32_t TileIndex(float v) const;
  float Edge(int32_t i) const { return static_cast<float>(i) * tile_m_; }
  const IkdTree* Find(int32_t tx, int32_t ty) const;
  // Continues a search (IkdTree::KNearestInto) from the query's own tile
  // into the rings of tiles around it, as far as the bound reaches.
  void SearchRings(const Eigen::Vector3f& query, size_t k, std::vector<IkdNeighbour>* best, float* bound2) const;
  void Recount();

  float tile_m_;
  IkdTreeOptions options_;
  std::unordered_map<uint64_t, std::unique_ptr<IkdTree>> tiles_;
  // The occupied tiles' index range: a search stops at the last ring that holds any.
  int32_t min_tx_ = 0, max_tx_ = -1, min_ty_ = 0, max_ty_ = -1;
  size_t size_ = 0;
};

}  // namespace forestinv::odometry
