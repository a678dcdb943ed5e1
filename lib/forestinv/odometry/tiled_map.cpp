#include "forestinv/odometry/tiled_map.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

namespace {

// Tile indices stay within ±2^30: far beyond any survey at any tile size.
constexpr float kMaxTileIndex = 1073741824.0f;

}  // namespace

TiledMap::TiledMap(double tile_m, IkdTreeOptions options) : tile_m_(static_cast<float>(tile_m)), options_(options) {
  if (!(tile_m > 0) || !std::isfinite(tile_m)) throw Error("odometry: the map's tile size must be > 0");
}

uint64_t TiledMap::Key(int32_t tx, int32_t ty) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(tx)) << 32) | static_cast<uint32_t>(ty);
}

std::pair<int32_t, int32_t> TiledMap::TileOfKey(uint64_t key) {
  return {static_cast<int32_t>(static_cast<uint32_t>(key >> 32)),
          static_cast<int32_t>(static_cast<uint32_t>(key & 0xFFFFFFFFu))};
}

int32_t TiledMap::TileIndex(float v) const {
  const float t = std::clamp(std::floor(v / tile_m_), -kMaxTileIndex, kMaxTileIndex);
  auto i = static_cast<int32_t>(t);
  // The division rounds: settle on the tile whose edges, computed as
  // everywhere else (index · tile_m in float), hold v in [lo, hi).
  if (v < Edge(i)) --i;
  if (v >= Edge(i + 1)) ++i;
  return i;
}

const IkdTree* TiledMap::Find(int32_t tx, int32_t ty) const {
  const auto it = tiles_.find(Key(tx, ty));
  return it == tiles_.end() ? nullptr : it->second.get();
}

void TiledMap::Recount() {
  size_ = 0;
  min_tx_ = min_ty_ = 0;
  max_tx_ = max_ty_ = -1;
  bool first = true;
  for (auto it = tiles_.begin(); it != tiles_.end();) {
    const size_t n = it->second->size();
    if (n == 0) {
      it = tiles_.erase(it);
      continue;
    }
    size_ += n;
    const auto [tx, ty] = TileOfKey(it->first);
    min_tx_ = first ? tx : std::min(min_tx_, tx);
    max_tx_ = first ? tx : std::max(max_tx_, tx);
    min_ty_ = first ? ty : std::min(min_ty_, ty);
    max_ty_ = first ? ty : std::max(max_ty_, ty);
    first = false;
    ++it;
  }
}

size_t TiledMap::InsertDownsampled(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags,
                                   double voxel_m, const std::function<bool(const Eigen::Vector3f&)>& admit_new) {
  if (tags.size() != points.size()) throw Error("ikd-tree: InsertDownsampled needs one tag per point");
  if (!(voxel_m > 0)) throw Error("ikd-tree: voxel size must be > 0");
  // Each tile's points, in the caller's order.
  struct Group {
    IkdTree* tree = nullptr;
    std::vector<Eigen::Vector3f> points;
    std::vector<uint32_t> tags;
    size_t inserted = 0;
  };
  std::vector<Group> groups;
  std::unordered_map<uint64_t, size_t> group_of;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) throw Error("ikd-tree: cannot insert a point that is not finite");
    const uint64_t key = Key(TileIndex(p.x()), TileIndex(p.y()));
    const auto [it, added] = group_of.try_emplace(key, groups.size());
    if (added) {
      std::unique_ptr<IkdTree>& tree = tiles_[key];
      if (!tree) tree = std::make_unique<IkdTree>(options_);
      groups.push_back({tree.get(), {}, {}, 0});
    }
    Group& g = groups[it->second];
    g.points.push_back(p);
    g.tags.push_back(tags[i]);
  }
  const auto fill = [&](Group& g) { g.inserted = g.tree->InsertDownsampled(g.points, g.tags, voxel_m, admit_new); };
  if (admit_new) {
    for (Group& g : groups) fill(g);
  } else {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, groups.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) fill(groups[i]);
    });
  }
  Recount();
  size_t inserted = 0;
  for (const Group& g : groups) inserted += g.inserted;
  return inserted;
}

size_t TiledMap::DeleteBox(const IkdBox& box) {
  size_t deleted = 0;
  for (auto& [key, tree] : tiles_) {
    const auto [tx, ty] = TileOfKey(key);
    if (box.max.x() <= Edge(tx) || box.min.x() >= Edge(tx + 1) || box.max.y() <= Edge(ty) ||
        box.min.y() >= Edge(ty + 1)) {
      continue;
    }
    deleted += tree->DeleteBox(box);
  }
  if (deleted > 0) Recount();
  return deleted;
}

void TiledMap::KNearest(const Eigen::Vector3f& query, int k, std::vector<IkdNeighbour>* out,
                        float max_distance_m) const {
  out->clear();
  if (k <= 0 || tiles_.empty()) return;
  const auto kk = static_cast<size_t>(k);
  out->reserve(kk + 1);
  float bound2 = std::isinf(max_distance_m) ? max_distance_m : max_distance_m * max_distance_m;
  if (const IkdTree* own = Find(TileIndex(query.x()), TileIndex(query.y()))) own->KNearestInto(query, kk, out, &bound2);
  SearchRings(query, kk, out, &bound2);
}

void TiledMap::KNearestBatch(const std::vector<Eigen::Vector3f>& queries, int k,
                             std::vector<std::vector<IkdNeighbour>>* outs, float max_distance_m) const {
  outs->resize(queries.size());
  for (auto& out : *outs) out.clear();
  if (k <= 0 || tiles_.empty()) return;
  const auto kk = static_cast<size_t>(k);
  const float reach2 = std::isinf(max_distance_m) ? max_distance_m : max_distance_m * max_distance_m;
  std::vector<float> bound2(queries.size(), reach2);
  std::vector<IkdTree::KnnWalk> walks(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) {
    const Eigen::Vector3f& q = queries[i];
    walks[i] = {Find(TileIndex(q.x()), TileIndex(q.y())), q, &(*outs)[i], &bound2[i]};
  }
  // The queries' own tiles interleaved; the rings (rarely needed) one by one.
  IkdTree::KNearestInterleaved(walks, kk);
  for (size_t i = 0; i < queries.size(); ++i) SearchRings(queries[i], kk, &(*outs)[i], &bound2[i]);
}

void TiledMap::SearchRings(const Eigen::Vector3f& query, size_t k, std::vector<IkdNeighbour>* best,
                           float* bound2) const {
  // Every tile of ring r (the tiles r steps away along x or y) lies at least
  // (r − 1)·tile_m + `edge` from the query, `edge` its distance to its own
  // tile's nearest side: the rings are searched outwards until that bound
  // passes the k-th point found.
  const int32_t tx = TileIndex(query.x()), ty = TileIndex(query.y());
  const float edge = std::max(0.0f, std::min({query.x() - Edge(tx), Edge(tx + 1) - query.x(),
                                               query.y() - Edge(ty), Edge(ty + 1) - query.y()}));
  if (edge * edge > *bound2) return;
  const int32_t rings = std::max({max_tx_ - tx, tx - min_tx_, max_ty_ - ty, ty - min_ty_});
  const auto search = [&](int32_t ix, int32_t iy) {
    const IkdTree* tree = Find(ix, iy);
    if (tree == nullptr) return;
    const float dx = std::max({Edge(ix) - query.x(), 0.0f, query.x() - Edge(ix + 1)});
    const float dy = std::max({Edge(iy) - query.y(), 0.0f, query.y() - Edge(iy + 1)});
    if (dx * dx + dy * dy > *bound2) return;
    tree->KNearestInto(query, k, best, bound2);
  };
  for (int32_t r = 1; r <= rings; ++r) {
    const float lower = static_cast<float>(r - 1) * tile_m_ + edge;
    if (lower * lower > *bound2) break;
    for (int32_t ix = tx - r; ix <= tx + r; ++ix) {
      search(ix, ty - r);
      search(ix, ty + r);
    }
    for (int32_t iy = ty - r + 1; iy <= ty + r - 1; ++iy) {
      search(tx - r, iy);
      search(tx + r, iy);
    }
  }
}

std::vector<IkdNeighbour> TiledMap::Points() const {
  std::vector<uint64_t> keys;
  keys.reserve(tiles_.size());
  for (const auto& [key, tree] : tiles_) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  std::vector<IkdNeighbour> out;
  out.reserve(size_);
  for (uint64_t key : keys) {
    const std::vector<IkdNeighbour> points = tiles_.at(key)->Points();
    out.insert(out.end(), points.begin(), points.end());
  }
  return out;
}

}  // namespace forestinv::odometry
