// The ikd-tree's searches: k nearest (one walk, or several interleaved),
// radius, box, and every point. The tree itself (nodes, buckets, insertion,
// deletion, rebuilds) is in ikd_tree.cpp.
#include "forestinv/odometry/ikd_tree.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace forestinv::odometry {

namespace {

// Keeps `best` sorted by distance (then by arrival, so ties stay in tree order)
// and at most k long.
inline void Offer(const IkdNeighbour& candidate, size_t k, std::vector<IkdNeighbour>* best) {
  auto it = std::upper_bound(best->begin(), best->end(), candidate,
                             [](const IkdNeighbour& a, const IkdNeighbour& b) {
                               return a.squared_distance_m2 < b.squared_distance_m2;
                             });
  if (best->size() == k) {
    if (it == best->end()) return;
    best->pop_back();
  }
  best->insert(it, candidate);
}

}  // namespace

void IkdTree::KNearest(const Eigen::Vector3f& query, int k, std::vector<IkdNeighbour>* out,
                       float max_distance_m) const {
  out->clear();
  if (k <= 0 || root_ < 0) return;
  out->reserve(static_cast<size_t>(k) + 1);
  float bound2 = std::isinf(max_distance_m) ? max_distance_m : max_distance_m * max_distance_m;
  KNearestInto(query, static_cast<size_t>(k), out, &bound2);
}

void IkdTree::KNearestInto(const Eigen::Vector3f& query, size_t k, std::vector<IkdNeighbour>* best,
                           float* bound2) const {
  if (k == 0 || root_ < 0) return;
  // One walk on its own (KNearestInterleaved takes turns between several).
  thread_local KnnStack pending;
  pending.Reset(root_);
  while (KnnStep(query, k, best, bound2, &pending)) {
  }
}

void IkdTree::Prefetch(int32_t n, bool whole) const {
  if (IsBucket(n)) {
    // Its box and points (the tags are read only for points taken); a far
    // subtree is often dropped by its box alone: then only the box's line.
    const char* p = reinterpret_cast<const char*>(&BucketAt(n));
    const size_t bytes = whole ? offsetof(Bucket, tag) : 1;
    for (size_t at = 0; at < bytes; at += 64) __builtin_prefetch(p + at);
    return;
  }
  __builtin_prefetch(&nodes_[static_cast<size_t>(n)]);  // one cache line (alignas(64))
}

bool IkdTree::KnnStep(const Eigen::Vector3f& q, size_t k, std::vector<IkdNeighbour>* best, float* bound2,
                      KnnStack* pending) const {
  // A depth-first walk: the far child goes below the near one on the stack,
  // so the near subtree is searched first and the bound it leaves prunes the
  // far one. A pending subtree is pruned first by its parent's splitting
  // plane, which costs no look at its node, then by the node's bounding box.
  while (!pending->empty()) {
    float plane_d2 = 0;
    const int32_t n = pending->Pop(&plane_d2);
    if (plane_d2 > *bound2) continue;
    const auto look = [&](const Eigen::Vector3f& point, uint32_t tag) {
      const float d2 = (point - q).squaredNorm();
      if (d2 > *bound2) return;
      Offer({point, tag, d2}, k, best);
      if (best->size() == k) *bound2 = std::min(*bound2, best->back().squared_distance_m2);
    };
    if (IsBucket(n)) {
      const Bucket& b = BucketAt(n);
      if (BoxDistance2(n, q) > *bound2) return true;
      for (int i = 0; i < b.count; ++i) {
        if (Alive(b, i)) look(b.point[i], b.tag[i]);
      }
      return true;
    }
    const Node& nd = nodes_[n];
    if (AllDeleted(n) || BoxDistance2(n, q) > *bound2) return true;
    if (!nd.deleted) look(nd.point, nd.tag);
    // Left holds coordinates below the split, right the rest (InsertAt, BuildRange).
    const float diff = q[nd.axis] - nd.split;
    const int32_t near = diff < 0 ? nd.left : nd.right;
    const int32_t far = diff < 0 ? nd.right : nd.left;
    if (far >= 0) {
      pending->Push(far, diff * diff);
      Prefetch(far, /*whole=*/false);
    }
    if (near >= 0) {
      pending->Push(near, 0.0f);
      Prefetch(near, /*whole=*/true);
    }
    return true;
  }
  return false;
}

void IkdTree::KNearestInterleaved(const std::vector<KnnWalk>& walks, size_t k) {
  // Eight walks in flight: enough to cover a memory access with the others'
  // turns, few enough that their nodes stay in the cache until their turn.
  constexpr size_t kLanes = 8;
  struct Lane {
    const KnnWalk* walk = nullptr;
    KnnStack pending;
  };
  std::array<Lane, kLanes> lanes;
  size_t next = 0, active = 0;
  const auto start = [&](Lane& lane) {
    lane.walk = nullptr;
    while (next < walks.size()) {
      const KnnWalk& w = walks[next++];
      if (k == 0 || w.tree == nullptr || w.tree->root_ < 0) continue;
      lane.walk = &w;
      lane.pending.Reset(w.tree->root_);
      w.tree->Prefetch(w.tree->root_, /*whole=*/true);
      return;
    }
  };
  for (Lane& lane : lanes) {
    start(lane);
    if (lane.walk != nullptr) ++active;
  }
  while (active > 0) {
    for (Lane& lane : lanes) {
      if (lane.walk == nullptr) continue;
      const KnnWalk& w = *lane.walk;
      if (w.tree->KnnStep(w.point, k, w.best, w.bound2, &lane.pending)) continue;
      start(lane);
      if (lane.walk == nullptr) --active;
    }
  }
}

void IkdTree::KNearestBatch(const std::vector<Eigen::Vector3f>& queries, int k,
                            std::vector<std::vector<IkdNeighbour>>* outs, float max_distance_m) const {
  outs->resize(queries.size());
  const float reach2 = std::isinf(max_distance_m) ? max_distance_m : max_distance_m * max_distance_m;
  std::vector<float> bound2(queries.size(), reach2);
  std::vector<KnnWalk> walks(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) {
    (*outs)[i].clear();
    walks[i] = {this, queries[i], &(*outs)[i], &bound2[i]};
  }
  if (k > 0) KNearestInterleaved(walks, static_cast<size_t>(k));
}

void IkdTree::RadiusAt(int32_t n, const Eigen::Vector3f& q, float r2, std::vector<IkdNeighbour>* out) const {
  if (n < 0 || AllDeleted(n) || BoxDistance2(n, q) > r2) return;
  if (IsBucket(n)) {
    const Bucket& b = BucketAt(n);
    for (int i = 0; i < b.count; ++i) {
      if (!Alive(b, i)) continue;
      const float d2 = (b.point[i] - q).squaredNorm();
      if (d2 <= r2) out->push_back({b.point[i], b.tag[i], d2});
    }
    return;
  }
  const Node& nd = nodes_[n];
  RadiusAt(nd.left, q, r2, out);
  if (!nd.deleted) {
    const float d2 = (nd.point - q).squaredNorm();
    if (d2 <= r2) out->push_back({nd.point, nd.tag, d2});
  }
  RadiusAt(nd.right, q, r2, out);
}

void IkdTree::RadiusSearch(const Eigen::Vector3f& query, float radius_m, std::vector<IkdNeighbour>* out) const {
  out->clear();
  if (root_ >= 0 && radius_m >= 0) RadiusAt(root_, query, radius_m * radius_m, out);
}

void IkdTree::BoxAt(int32_t n, const IkdBox& box, std::vector<IkdNeighbour>* out) const {
  if (n < 0 || AllDeleted(n)) return;
  if (IsBucket(n)) {
    const Bucket& b = BucketAt(n);
    if (box.Misses(b.box_min, b.box_max)) return;
    for (int i = 0; i < b.count; ++i) {
      if (Alive(b, i) && box.Contains(b.point[i])) out->push_back({b.point[i], b.tag[i], 0.0f});
    }
    return;
  }
  const Node& nd = nodes_[n];
  if (box.Misses(nd.box_min, nd.box_max)) return;
  BoxAt(nd.left, box, out);
  if (!nd.deleted && box.Contains(nd.point)) out->push_back({nd.point, nd.tag, 0.0f});
  BoxAt(nd.right, box, out);
}

void IkdTree::BoxSearch(const IkdBox& box, std::vector<IkdNeighbour>* out) const {
  out->clear();
  BoxAt(root_, box, out);
}

void IkdTree::PointsAt(int32_t n, std::vector<IkdNeighbour>* out) const {
  if (n < 0 || AllDeleted(n)) return;
  if (IsBucket(n)) {
    const Bucket& b = BucketAt(n);
    for (int i = 0; i < b.count; ++i) {
      if (Alive(b, i)) out->push_back({b.point[i], b.tag[i], 0.0f});
    }
    return;
  }
  const Node& nd = nodes_[n];
  PointsAt(nd.left, out);
  if (!nd.deleted) out->push_back({nd.point, nd.tag, 0.0f});
  PointsAt(nd.right, out);
}

std::vector<IkdNeighbour> IkdTree::Points() const {
  std::vector<IkdNeighbour> out;
  out.reserve(size());
  PointsAt(root_, &out);
  return out;
}

}  // namespace forestinv::odometry
