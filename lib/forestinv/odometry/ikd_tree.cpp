#include "forestinv/odometry/ikd_tree.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

IkdTree::IkdTree(IkdTreeOptions options) : options_(options) {
  if (!(options_.balance_alpha > 0.5 && options_.balance_alpha < 1)) {
    throw Error("ikd-tree: balance_alpha must be in (0.5, 1)");
  }
  if (!(options_.delete_alpha > 0 && options_.delete_alpha < 1)) {
    throw Error("ikd-tree: delete_alpha must be in (0, 1)");
  }
  if (options_.min_rebuild_size < 1) throw Error("ikd-tree: min_rebuild_size must be >= 1");
  if (!(options_.compact_growth >= 0)) throw Error("ikd-tree: compact_growth must be >= 0");
}

int32_t IkdTree::NewNode(const Eigen::Vector3f& point, uint32_t tag) {
  if (free_.empty() && nodes_.size() >= static_cast<size_t>(kBucketBit)) throw Error("ikd-tree: too many points");
  Node node;
  node.point = point;
  node.box_min = node.box_max = point;
  node.split = point[node.axis];
  node.tag = tag;
  if (!free_.empty()) {
    const int32_t n = free_.back();
    free_.pop_back();
    nodes_[n] = node;
    return n;
  }
  nodes_.push_back(node);
  return static_cast<int32_t>(nodes_.size() - 1);
}

int32_t IkdTree::NewBucket() {
  int32_t b = 0;
  if (!free_buckets_.empty()) {
    b = free_buckets_.back();
    free_buckets_.pop_back();
    buckets_[static_cast<size_t>(b)].count = 0;
    buckets_[static_cast<size_t>(b)].deleted = 0;
  } else {
    if (buckets_.size() >= static_cast<size_t>(kBucketBit)) throw Error("ikd-tree: too many points");
    b = static_cast<int32_t>(buckets_.size());
    buckets_.emplace_back();
  }
  return b | kBucketBit;
}

void IkdTree::FreeBucket(int32_t n) { free_buckets_.push_back(n & ~kBucketBit); }

template <class Doomed>
int32_t IkdTree::DeleteInBucket(int32_t n, const Doomed& doomed, size_t* count) {
  Bucket& b = BucketAt(n);
  for (int i = 0; i < b.count; ++i) {
    if (Alive(b, i) && doomed(b.point[i])) {
      b.deleted |= 1u << i;
      ++*count;
    }
  }
  if (!AllDeleted(n)) return n;
  FreeBucket(n);  // emptied: the parent's counts and box follow from its children
  return -1;
}

void IkdTree::AddToBucket(Bucket* b, const Eigen::Vector3f& point, uint32_t tag) {
  if (b->count == 0) {
    b->box_min = b->box_max = point;
  } else {
    b->box_min = b->box_min.cwiseMin(point);
    b->box_max = b->box_max.cwiseMax(point);
  }
  b->point[b->count] = point;
  b->tag[b->count] = tag;
  ++b->count;
}

int32_t IkdTree::InsertIntoBucket(int32_t n, const Eigen::Vector3f& point, uint32_t tag) {
  Bucket& b = BucketAt(n);
  if (b.count < kBucketPoints) {
    AddToBucket(&b, point, tag);
    return n;
  }
  if (b.deleted != 0) {
    // Full with deleted points: they go, and the point takes a freed place.
    const int held = b.count;
    const uint32_t deleted = b.deleted;
    b.count = 0;
    b.deleted = 0;
    for (int i = 0; i < held; ++i) {
      if (((deleted >> i) & 1u) == 0) AddToBucket(&b, b.point[i], b.tag[i]);
    }
    AddToBucket(&b, point, tag);
    return n;
  }
  return Rebuild(n, &point, tag);  // full: split into a node and two buckets
}

void IkdTree::PushDown(int32_t n) {
  if (!nodes_[n].tree_deleted) return;
  for (const int32_t c : {nodes_[n].left, nodes_[n].right}) {
    if (c < 0) continue;
    if (IsBucket(c)) {
      Bucket& b = BucketAt(c);
      b.deleted = AllOf(b.count);
      continue;
    }
    nodes_[c].tree_deleted = nodes_[c].deleted = true;
    nodes_[c].invalid = nodes_[c].size;
  }
  // The label now sits on the children; the node's own point stays deleted, and
  // a later insert below it must not be hidden by a stale subtree label.
  nodes_[n].tree_deleted = false;
}

void IkdTree::Update(int32_t n) {
  Node& nd = nodes_[n];
  nd.size = 1 + SizeOf(nd.left) + SizeOf(nd.right);
  nd.invalid = (nd.deleted ? 1 : 0) + InvalidOf(nd.left) + InvalidOf(nd.right);
  nd.box_min = nd.box_max = nd.point;
  for (const int32_t c : {nd.left, nd.right}) {
    if (c < 0) continue;
    nd.box_min = nd.box_min.cwiseMin(BoxMin(c));
    nd.box_max = nd.box_max.cwiseMax(BoxMax(c));
  }
}

void IkdTree::Collect(int32_t n, std::vector<Eigen::Vector3f>* points, std::vector<uint32_t>* tags) {
  if (n < 0) return;
  if (IsBucket(n)) {
    const Bucket& b = BucketAt(n);
    for (int i = 0; i < b.count; ++i) {
      if (!Alive(b, i)) continue;
      points->push_back(b.point[i]);
      tags->push_back(b.tag[i]);
    }
    FreeBucket(n);
    return;
  }
  PushDown(n);
  Collect(nodes_[n].left, points, tags);
  if (!nodes_[n].deleted) {
    points->push_back(nodes_[n].point);
    tags->push_back(nodes_[n].tag);
  }
  Collect(nodes_[n].right, points, tags);
  free_.push_back(n);
}

int32_t IkdTree::BuildRange(std::vector<BuildItem>& items, size_t begin, size_t end) {
  if (begin >= end) return -1;
  if (end - begin <= static_cast<size_t>(kBucketPoints)) {
    const int32_t b = NewBucket();
    for (size_t i = begin; i < end; ++i) AddToBucket(&BucketAt(b), items[i].point, items[i].tag);
    return b;
  }
  Eigen::Vector3f lo = items[begin].point, hi = lo;
  for (size_t i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(items[i].point);
    hi = hi.cwiseMax(items[i].point);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const size_t mid = begin + (end - begin) / 2;
  // Ties broken by input position, so the build is a function of the input
  // alone. The items are moved themselves, not indices to them: the median
  // search then reads memory in order.
  std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                   [axis](const BuildItem& a, const BuildItem& b) {
                     const float pa = a.point[axis], pb = b.point[axis];
                     return pa < pb || (pa == pb && a.index < b.index);
                   });
  const int32_t n = NewNode(items[mid].point, items[mid].tag);
  nodes_[n].axis = static_cast<uint8_t>(axis);
  nodes_[n].split = items[mid].point[axis];
  const int32_t left = BuildRange(items, begin, mid);
  const int32_t right = BuildRange(items, mid + 1, end);
  nodes_[n].left = left;
  nodes_[n].right = right;
  Update(n);
  return n;
}

int32_t IkdTree::BuildFrom(std::vector<Eigen::Vector3f>& points, std::vector<uint32_t>& tags) {
  std::vector<BuildItem> items(points.size());
  for (size_t i = 0; i < points.size(); ++i) items[i] = {points[i], tags[i], static_cast<uint32_t>(i)};
  return BuildRange(items, 0, items.size());
}

int32_t IkdTree::Rebuild(int32_t n, const Eigen::Vector3f* extra_point, uint32_t extra_tag) {
  std::vector<Eigen::Vector3f> points;
  std::vector<uint32_t> tags;
  points.reserve(SizeOf(n) + 1);
  tags.reserve(SizeOf(n) + 1);
  Collect(n, &points, &tags);
  if (extra_point != nullptr) {
    points.push_back(*extra_point);
    tags.push_back(extra_tag);
  }
  ++stats_.rebuilds;
  stats_.rebuilt_points += points.size();
  return BuildFrom(points, tags);
}

bool IkdTree::NeedsRebuild(uint32_t size, uint32_t largest_child, uint32_t invalid) const {
  if (size < static_cast<uint32_t>(options_.min_rebuild_size)) return false;
  return largest_child > options_.balance_alpha * size || invalid > options_.delete_alpha * size;
}

void IkdTree::Build(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags) {
  if (!tags.empty() && tags.size() != points.size()) {
    throw Error("ikd-tree: Build got " + std::to_string(tags.size()) + " tags for " +
                std::to_string(points.size()) + " points");
  }
  nodes_.clear();
  free_.clear();
  buckets_.clear();
  free_buckets_.clear();
  ForgetCubes();
  cubes_failed_ = false;
  std::vector<Eigen::Vector3f> p = points;
  std::vector<uint32_t> t = tags;
  if (t.empty()) {
    t.resize(p.size());
    std::iota(t.begin(), t.end(), 0u);
  }
  nodes_.reserve(p.size() / 4 + 1);
  buckets_.reserve(p.size() / 4 + 1);
  root_ = BuildFrom(p, t);
  compacted_size_ = p.size();
}

int32_t IkdTree::InsertAt(int32_t n, const Eigen::Vector3f& point, uint32_t tag) {
  if (n < 0) {
    const int32_t b = NewBucket();
    AddToBucket(&BucketAt(b), point, tag);
    return b;
  }
  if (IsBucket(n)) return InsertIntoBucket(n, point, tag);
  PushDown(n);
  const Node& nd = nodes_[n];
  const bool go_left = point[nd.axis] < nd.split;
  const int32_t child = go_left ? nd.left : nd.right;
  // The sibling's counts follow from this node's and the child's, so the walk
  // reads one node per level, not the sibling as well (a cache miss each).
  const uint32_t child_size = SizeOf(child), child_invalid = InvalidOf(child);
  const uint32_t other = nd.size - 1 - child_size;
  const uint32_t other_invalid = nd.invalid - (nd.deleted ? 1 : 0) - child_invalid;
  // The balance check is made on the way down, with the sizes the insert will
  // give, so the top-most subtree that goes out of balance is the one rebuilt
  // (rebuilding below it first would be wasted work).
  if (NeedsRebuild(nd.size + 1, std::max(child_size + 1, other), nd.invalid)) return Rebuild(n, &point, tag);
  const int32_t c = InsertAt(child, point, tag);
  Node& m = nodes_[n];
  if (go_left) {
    m.left = c;
  } else {
    m.right = c;
  }
  // From the child, not size + 1: a rebuild below may have dropped deleted
  // nodes. The box grows by the point; after such a rebuild it may be larger
  // than the subtree's points need, which only makes it a looser bound.
  m.size = 1 + other + SizeOf(c);
  m.invalid = (m.deleted ? 1 : 0) + other_invalid + InvalidOf(c);
  m.box_min = m.box_min.cwiseMin(point);
  m.box_max = m.box_max.cwiseMax(point);
  return n;
}

void IkdTree::Insert(const Eigen::Vector3f& point, uint32_t tag) {
  if (!point.allFinite()) throw Error("ikd-tree: cannot insert a point that is not finite");
  root_ = InsertAt(root_, point, tag);
  if (cubes_valid_) AddToCubes(point);
}

bool IkdTree::CubeKey(const Eigen::Vector3f& p, float cube_m, uint64_t* key) {
  constexpr int64_t kOffset = int64_t{1} << 20;
  constexpr int64_t kMask = (int64_t{1} << 21) - 1;
  const Eigen::Vector3f c = (p / cube_m).array().floor().matrix();
  uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    if (!(std::abs(c[a]) < static_cast<float>(kOffset))) return false;
    const int64_t v = static_cast<int64_t>(c[a]) + kOffset;
    if (v < 0 || v > kMask) return false;
    k = (k << 21) | static_cast<uint64_t>(v);
  }
  *key = k;  // 63 bits: never kNoCube
  return true;
}

IkdTree::CubeSlot& IkdTree::CubeAt(uint64_t key) {
  // At most 70 % full (linear probing stays short), growing by doubling.
  if (cubes_.empty() || 10 * (cubes_used_ + 1) > 7 * cubes_.size()) {
    std::vector<CubeSlot> old;
    old.swap(cubes_);
    cube_bits_ = old.empty() ? 10 : cube_bits_ + 1;  // small first: a tile of a TiledMap may hold few
    cubes_.assign(size_t{1} << cube_bits_, CubeSlot{});
    cubes_used_ = 0;
    for (const CubeSlot& c : old) {
      if (c.key != kNoCube) CubeAt(c.key) = c;
    }
  }
  const size_t mask = cubes_.size() - 1;
  for (size_t s = CubeHome(key);; s = (s + 1) & mask) {
    if (cubes_[s].key == key) return cubes_[s];
    if (cubes_[s].key == kNoCube) {
      cubes_[s].key = key;
      cubes_[s].count = 0;
      ++cubes_used_;
      return cubes_[s];
    }
  }
}

uint32_t IkdTree::CubeCount(uint64_t key) const {
  if (cubes_.empty()) return 0;
  const size_t mask = cubes_.size() - 1;
  for (size_t s = CubeHome(key);; s = (s + 1) & mask) {
    if (cubes_[s].key == key) return cubes_[s].count;
    if (cubes_[s].key == kNoCube) return 0;
  }
}

void IkdTree::AddToCubes(const Eigen::Vector3f& p) {
  uint64_t key = 0;
  if (!CubeKey(p, cube_m_, &key)) {
    ForgetCubes();
    cubes_failed_ = true;
    return;
  }
  CubeSlot& c = CubeAt(key);
  if (++c.count == 1) {
    c.point = p;
  } else if (c.count == 2) {
    ++crowded_cubes_;
  }
}

void IkdTree::ForgetCubes() {
  cubes_valid_ = false;
  std::vector<CubeSlot>().swap(cubes_);
  cube_bits_ = 0;
  cubes_used_ = 0;
  crowded_cubes_ = 0;
}

void IkdTree::IndexCubes(float cube_m) {
  ForgetCubes();
  cubes_failed_ = false;
  cube_m_ = cube_m;
  cubes_valid_ = true;
  for (const IkdNeighbour& q : Points()) {
    AddToCubes(q.point);
    if (!cubes_valid_) return;
  }
}

size_t IkdTree::InsertDownsampled(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags,
                                  double voxel_m, const std::function<bool(const Eigen::Vector3f&)>& admit_new) {
  if (tags.size() != points.size()) throw Error("ikd-tree: InsertDownsampled needs one tag per point");
  if (!(voxel_m > 0)) throw Error("ikd-tree: voxel size must be > 0");
  const float voxel = static_cast<float>(voxel_m);
  if ((!cubes_valid_ || cube_m_ != voxel) && !(cubes_failed_ && cube_m_ == voxel)) IndexCubes(voxel);
  size_t inserted = 0;
  std::vector<IkdNeighbour> in_voxel;
  // The cube table is far larger than the cache: the home slots of the
  // points a little ahead are fetched while this one is placed.
  constexpr size_t kAhead = 8;
  const auto prefetch = [&](size_t i) {
    uint64_t key = 0;
    if (i < points.size() && cubes_valid_ && !cubes_.empty() && CubeKey(points[i], voxel, &key)) {
      __builtin_prefetch(&cubes_[CubeHome(key)]);
    }
  };
  for (size_t i = 0; i < kAhead; ++i) prefetch(i);
  for (size_t i = 0; i < points.size(); ++i) {
    prefetch(i + kAhead);
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite()) throw Error("ikd-tree: cannot insert a point that is not finite");
    const Eigen::Vector3f lo = (p / voxel).array().floor().matrix() * voxel;
    const Eigen::Vector3f centre = lo + Eigen::Vector3f::Constant(0.5f * voxel);
    const float d_new = (p - centre).squaredNorm();
    uint64_t key = 0;
    if (cubes_valid_ && !CubeKey(p, voxel, &key)) {
      ForgetCubes();
      cubes_failed_ = true;
    }
    if (!cubes_valid_) {
      // Without the index (a point beyond its range): the cube's points by a box search.
      in_voxel.clear();
      BoxSearch({lo, lo + Eigen::Vector3f::Constant(voxel)}, &in_voxel);
      bool keep = true;
      for (const auto& q : in_voxel) keep = keep && (q.point - centre).squaredNorm() > d_new;
      if (!keep || (in_voxel.empty() && admit_new && !admit_new(p))) continue;
      for (const auto& q : in_voxel) DeletePoint(q.point);
      root_ = InsertAt(root_, p, tags[i]);
      ++inserted;
      continue;
    }
    // An empty cube is looked up without taking a slot: a refused point leaves none.
    if (admit_new && CubeCount(key) == 0 && !admit_new(p)) continue;
    CubeSlot& cube = CubeAt(key);
    if (cube.count == 1 && (cube.point - centre).squaredNorm() <= d_new) continue;
    if (cube.count > 1) {
      // Several points (put in by Insert or Build): found by a box search a
      // little larger than the cube, kept to those whose key is the cube's.
      in_voxel.clear();
      const Eigen::Vector3f margin = Eigen::Vector3f::Constant(1e-3f * voxel);
      BoxSearch({lo - margin, lo + Eigen::Vector3f::Constant(voxel) + margin}, &in_voxel);
      bool keep = true;
      for (const auto& q : in_voxel) {
        uint64_t qk = 0;
        if (CubeKey(q.point, voxel, &qk) && qk == key) keep = keep && (q.point - centre).squaredNorm() > d_new;
      }
      if (!keep) continue;
      for (const auto& q : in_voxel) {
        uint64_t qk = 0;
        if (CubeKey(q.point, voxel, &qk) && qk == key) DeletePoint(q.point);
      }
      --crowded_cubes_;
    } else if (cube.count == 1) {
      if (ReplaceInPlace(cube.point, p, tags[i])) {
        cube.point = p;
        ++inserted;
        continue;
      }
      DeletePoint(cube.point);
    }
    cube.count = 1;
    cube.point = p;
    root_ = InsertAt(root_, p, tags[i]);
    ++inserted;
  }
  const size_t n = size();
  if (options_.compact_growth > 0 && n >= static_cast<size_t>(options_.min_compact_size) &&
      static_cast<double>(n) > (1.0 + options_.compact_growth) * static_cast<double>(compacted_size_)) {
    Compact();
    compacted_size_ = n;
  }
  return inserted;
}

void IkdTree::Compact() {
  // New numbers in depth-first order (an explicit stack: no recursion on
  // deep trees), for the nodes and the buckets apart, then both are moved
  // there in place, cycle by cycle: no second array, so no fresh pages to
  // fault in and no reallocation on the next insert (a copy sized to the tree
  // was reallocated at once).
  constexpr int32_t kUnused = -1;
  std::vector<int32_t> number(nodes_.size(), kUnused), bucket_number(buckets_.size(), kUnused);
  int32_t next = 0, next_bucket = 0;
  std::vector<int32_t> stack;
  if (root_ >= 0) stack.push_back(root_);
  while (!stack.empty()) {
    const int32_t n = stack.back();
    stack.pop_back();
    if (IsBucket(n)) {
      bucket_number[static_cast<size_t>(n & ~kBucketBit)] = next_bucket++;
      continue;
    }
    number[n] = next++;
    if (nodes_[n].right >= 0) stack.push_back(nodes_[n].right);
    if (nodes_[n].left >= 0) stack.push_back(nodes_[n].left);
  }
  const auto renumber = [&](int32_t c) {
    if (c < 0) return c;
    return IsBucket(c) ? bucket_number[static_cast<size_t>(c & ~kBucketBit)] | kBucketBit : number[c];
  };
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (number[i] == kUnused) continue;
    Node& nd = nodes_[i];
    nd.left = renumber(nd.left);
    nd.right = renumber(nd.right);
  }
  root_ = renumber(root_);
  // Free slots go after the tree, to be cut off.
  const auto move_in_place = [kUnused](auto& items, std::vector<int32_t>& to, int32_t used) {
    int32_t after = used;
    for (auto& t : to) {
      if (t == kUnused) t = after++;
    }
    for (size_t i = 0; i < items.size(); ++i) {
      while (to[i] != static_cast<int32_t>(i)) {
        const int32_t j = to[i];
        std::swap(items[i], items[static_cast<size_t>(j)]);
        std::swap(to[i], to[static_cast<size_t>(j)]);
      }
    }
    items.resize(static_cast<size_t>(used));
  };
  move_in_place(nodes_, number, next);
  move_in_place(buckets_, bucket_number, next_bucket);
  free_.clear();
  free_buckets_.clear();
  ++stats_.compactions;
}

int32_t IkdTree::DeleteAt(int32_t n, const IkdBox& box, size_t* count) {
  if (n < 0 || AllDeleted(n)) return n;
  if (IsBucket(n)) {
    if (box.Misses(BoxMin(n), BoxMax(n))) return n;
    return DeleteInBucket(n, [&](const Eigen::Vector3f& q) { return box.Contains(q); }, count);
  }
  if (box.Misses(nodes_[n].box_min, nodes_[n].box_max)) return n;
  PushDown(n);
  if (box.Holds(nodes_[n].box_min, nodes_[n].box_max)) {
    Node& nd = nodes_[n];
    *count += nd.size - nd.invalid;
    nd.tree_deleted = nd.deleted = true;
    nd.invalid = nd.size;
    return n;  // the parent's delete_alpha check rebuilds it away
  }
  if (!nodes_[n].deleted && box.Contains(nodes_[n].point)) {
    nodes_[n].deleted = true;
    ++*count;
  }
  const int32_t left = DeleteAt(nodes_[n].left, box, count);
  nodes_[n].left = left;
  const int32_t right = DeleteAt(nodes_[n].right, box, count);
  nodes_[n].right = right;
  Update(n);
  const Node& nd = nodes_[n];
  if (NeedsRebuild(nd.size, std::max(SizeOf(nd.left), SizeOf(nd.right)), nd.invalid)) {
    return Rebuild(n, nullptr, 0);
  }
  return n;
}

size_t IkdTree::DeleteInTree(const IkdBox& box) {
  size_t count = 0;
  root_ = DeleteAt(root_, box, &count);
  // A root that is entirely deleted (possible below min_rebuild_size) is dropped.
  if (root_ >= 0 && AllDeleted(root_)) root_ = Rebuild(root_, nullptr, 0);
  return count;
}

int32_t IkdTree::DeletePointAt(int32_t n, const Eigen::Vector3f& p, size_t* count) {
  if (n < 0 || AllDeleted(n)) return n;
  if (IsBucket(n)) return DeleteInBucket(n, [&](const Eigen::Vector3f& q) { return q == p; }, count);
  if ((p.array() < nodes_[n].box_min.array()).any() || (p.array() > nodes_[n].box_max.array()).any()) return n;
  PushDown(n);
  // Coordinates below the split are on the left, above it on the right, equal
  // ones on either side (InsertAt sends them right, BuildRange either way).
  const uint8_t axis = nodes_[n].axis;
  const float split = nodes_[n].split, v = p[axis];
  const bool walk_left = v <= split, walk_right = v >= split;
  // A child not walked keeps its counts, which follow from this node's and
  // the walked child's: the sibling is not read.
  const int32_t left = nodes_[n].left, right = nodes_[n].right;
  const uint32_t size = nodes_[n].size, invalid = nodes_[n].invalid;
  uint32_t own = nodes_[n].deleted ? 1 : 0;
  uint32_t left_size = 0, left_invalid = 0, right_size = 0, right_invalid = 0;
  if (walk_left) {
    left_size = SizeOf(left);
    left_invalid = InvalidOf(left);
  }
  if (walk_right) {
    right_size = SizeOf(right);
    right_invalid = InvalidOf(right);
  }
  if (!walk_left) {
    left_size = size - 1 - right_size;
    left_invalid = invalid - own - right_invalid;
  }
  if (!walk_right) {
    right_size = size - 1 - left_size;
    right_invalid = invalid - own - left_invalid;
  }
  if (own == 0 && nodes_[n].point == p) {
    nodes_[n].deleted = true;
    own = 1;
    ++*count;
  }
  if (walk_left) {
    const int32_t l = DeletePointAt(left, p, count);
    nodes_[n].left = l;
    left_size = SizeOf(l);
    left_invalid = InvalidOf(l);
  }
  if (walk_right) {
    const int32_t r = DeletePointAt(right, p, count);
    nodes_[n].right = r;
    right_size = SizeOf(r);
    right_invalid = InvalidOf(r);
  }
  // The box still holds every node of the subtree (deleted ones included)
  // unless a rebuild below dropped some: then it is a looser bound, no less right.
  Node& nd = nodes_[n];
  nd.size = 1 + left_size + right_size;
  nd.invalid = own + left_invalid + right_invalid;
  if (NeedsRebuild(nd.size, std::max(left_size, right_size), nd.invalid)) return Rebuild(n, nullptr, 0);
  return n;
}

bool IkdTree::ReplaceInPlace(const Eigen::Vector3f& from, const Eigen::Vector3f& to, uint32_t tag) {
  // The walk follows `from` down by the splits; a coordinate on a split
  // could be on either side (BuildRange), which is left to the caller's
  // delete and insert, as is a `to` on the other side of any split.
  thread_local std::vector<int32_t> path;
  path.clear();
  // The boxes above grow by `to`; `from`'s place in them is a looser bound, no less right.
  const auto replaced = [&] {
    for (const int32_t a : path) {
      nodes_[a].box_min = nodes_[a].box_min.cwiseMin(to);
      nodes_[a].box_max = nodes_[a].box_max.cwiseMax(to);
    }
    ++stats_.replaced_in_place;
    return true;
  };
  for (int32_t n = root_; n >= 0;) {
    if (AllDeleted(n)) return false;  // so no subtree label waits to be pushed down here
    if (IsBucket(n)) {
      // No split inside a bucket: any point of it may be replaced.
      Bucket& b = BucketAt(n);
      for (int i = 0; i < b.count; ++i) {
        if (!Alive(b, i) || b.point[i] != from) continue;
        b.point[i] = to;
        b.tag[i] = tag;
        b.box_min = b.box_min.cwiseMin(to);
        b.box_max = b.box_max.cwiseMax(to);
        return replaced();
      }
      return false;
    }
    Node& nd = nodes_[n];
    path.push_back(n);
    if (!nd.deleted && nd.point == from) {
      nd.point = to;
      nd.tag = tag;
      return replaced();
    }
    const float v = from[nd.axis], w = to[nd.axis];
    if (v == nd.split) return false;
    if (v < nd.split) {
      if (!(w <= nd.split)) return false;
      n = nd.left;
    } else {
      if (!(w >= nd.split)) return false;
      n = nd.right;
    }
  }
  return false;
}

void IkdTree::DeletePoint(const Eigen::Vector3f& p) {
  size_t count = 0;
  root_ = DeletePointAt(root_, p, &count);
  // A root that is entirely deleted (possible below min_rebuild_size) is dropped.
  if (root_ >= 0 && AllDeleted(root_)) root_ = Rebuild(root_, nullptr, 0);
}

size_t IkdTree::DeleteBox(const IkdBox& box) {
  const size_t count = DeleteInTree(box);
  if (!cubes_valid_ || count == 0) return count;
  if (crowded_cubes_ > 0) {
    ForgetCubes();  // a crowded cube's points are not in the index
    return count;
  }
  // The deleted points are exactly those the box contains: drop their cubes.
  std::vector<CubeSlot> kept;
  for (const CubeSlot& c : cubes_) {
    if (c.key != kNoCube && !box.Contains(c.point)) kept.push_back(c);
  }
  const float cube_m = cube_m_;
  ForgetCubes();
  cube_m_ = cube_m;
  cubes_valid_ = true;
  for (const CubeSlot& c : kept) CubeAt(c.key) = c;
  return count;
}

size_t IkdTree::size() const { return SizeOf(root_) - InvalidOf(root_); }

size_t IkdTree::points_held() const { return SizeOf(root_); }

int IkdTree::HeightAt(int32_t n) const {
  if (n < 0) return 0;
  if (IsBucket(n)) return 1;
  return 1 + std::max(HeightAt(nodes_[n].left), HeightAt(nodes_[n].right));
}

int IkdTree::Height() const { return HeightAt(root_); }

}  // namespace forestinv::odometry
