#pragma once
// An incremental k-d tree for the odometry map, after the idea of ikd-Tree
// (Cai, Xu, Zhang: "ikd-Tree: An Incremental K-D Tree for Robotic
// Applications", 2021): points are inserted one by one into the leaf their
// coordinates lead to, deleted lazily (a label on a node, or on a whole
// subtree for a box delete, pushed down only when a later change passes
// through), and a subtree is rebuilt into a balanced one when
//   - one child holds more than balance_alpha of its points, or
//   - more than delete_alpha of its points are deleted.
// Unlike ikd-Tree, rebuilds happen synchronously inside the call that
// triggered them (no second thread), so the tree — and every query answer —
// depends only on the sequence of calls.
//
// Each subtree keeps the bounding box of its points, so searches prune by the
// distance to a box rather than to a splitting plane; a point is always found
// whatever way the splits fell. The bottom of the tree is buckets of up to
// kBucketPoints points without splits (a build splits until a bucket holds
// the rest; an insert fills its bucket and splits a full one into a node and
// two buckets), searched point by point. Coordinates are float: map
// coordinates are local (tens to hundreds of metres), where float resolves ~10 µm.
//
// Queries are const and may run in parallel with each other, not with changes.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace forestinv::odometry {

struct IkdTreeOptions {
  // Rebuild a subtree when one child holds more than this fraction of its nodes
  // (0.5 < alpha < 1; ikd-Tree's α_bal).
  double balance_alpha = 0.7;
  // Rebuild a subtree when more than this fraction of its points are deleted (α_del).
  double delete_alpha = 0.5;
  // Subtrees of fewer points are not rebuilt (a small subtree is cheap to search).
  int min_rebuild_size = 16;
  // After a downsampled insertion, renumber the nodes in depth-first order
  // once the tree holds this fraction more points than at the last compaction
  // (0 never). Inserted nodes land wherever the free list or the end of the
  // node array has room, so a grown tree's searches walk memory at random;
  // compacting made the odometry's kNN ~1.3× faster. The tree's shape stays
  // as it is: the nodes are moved in place. (Until 2026-12-22 it rebuilt the
  // whole tree, and those median splits of millions of points took ~10 % of
  // the odometry's CPU; until 2026-12-24 it copied the nodes to a new array,
  // whose fresh pages and the reallocation on the next insert cost ~6 %.)
  double compact_growth = 0.25;
  // ...and only once it has at least this many points.
  int min_compact_size = 20000;
};

// An axis-aligned box [min, max): min inclusive, max exclusive, so voxels tile
// space without sharing a point.
struct IkdBox {
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
  bool Contains(const Eigen::Vector3f& p) const {
    return (p.array() >= min.array()).all() && (p.array() < max.array()).all();
  }
  // Against a subtree's bounding box [lo, hi] (closed: its extreme points are
  // in it; this box is half-open): no point of it inside, or every point.
  bool Misses(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) const {
    return (hi.array() < min.array()).any() || (lo.array() >= max.array()).any();
  }
  bool Holds(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) const {
    return (lo.array() >= min.array()).all() && (hi.array() < max.array()).all();
  }
};

struct IkdNeighbour {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  uint32_t tag = 0;               // the caller's payload given at insertion
  float squared_distance_m2 = 0;  // to the query
};

struct IkdTreeStats {
  uint64_t rebuilds = 0;          // subtree rebuilds so far
  uint64_t rebuilt_points = 0;    // points placed by those rebuilds
  uint64_t compactions = 0;       // whole-tree rebuilds for memory locality (compact_growth)
  uint64_t replaced_in_place = 0; // InsertDownsampled's replacements made in the old point's node
};

class IkdTree {
 public:
  // A subtree of at most this many points is a bucket: its points side by
  // side, without splits (see Bucket).
  static constexpr int kBucketPoints = 32;

  explicit IkdTree(IkdTreeOptions options = {});

  // Replaces the content with a balanced tree of `points` (tags: same size, or
  // empty for tags 0..n-1).
  void Build(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags = {});
  void Insert(const Eigen::Vector3f& point, uint32_t tag);
  // Insertion with on-tree voxel downsampling (ikd-Tree's "Add_Points with
  // downsampling"): space is cut into cubes of voxel_m; a point goes in when
  // its cube holds no point, or when it is nearer the cube's centre than every
  // point the cube holds, which are then deleted. So each cube keeps one point,
  // the most central one seen. Returns the number of points inserted. (A
  // point's cube is floor(p / voxel_m) per axis; an index of the occupied
  // cubes, kept while the cube size stays the same, answers "what does this
  // cube hold" without a box search.)
  // `admit_new`, when given, is asked before a point fills an empty cube and
  // the point goes in only when it says yes (a cap on the map's growth); a
  // point that replaces a cube's point is not asked.
  size_t InsertDownsampled(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& tags,
                           double voxel_m, const std::function<bool(const Eigen::Vector3f&)>& admit_new = {});
  // Deletes every point inside `box`; returns how many were deleted.
  size_t DeleteBox(const IkdBox& box);

  // The k nearest points to `query` within max_distance_m, nearest first (ties
  // in tree order). Fewer than k when the tree holds fewer within reach.
  void KNearest(const Eigen::Vector3f& query, int k, std::vector<IkdNeighbour>* out,
                float max_distance_m = std::numeric_limits<float>::infinity()) const;
  // Continues a k-nearest search into this tree: `best` (nearest first, at
  // most k) takes this tree's points within sqrt(*bound2), and *bound2 shrinks
  // to the k-th's squared distance once k are held. KNearest is this from an
  // empty list and the squared reach; a search over several trees (TiledMap)
  // passes the list and bound from one tree to the next.
  void KNearestInto(const Eigen::Vector3f& query, size_t k, std::vector<IkdNeighbour>* best, float* bound2) const;
  // One search for KNearestInterleaved: KNearestInto(point, k, best, bound2)
  // on `tree` (none when null).
  struct KnnWalk {
    const IkdTree* tree = nullptr;
    Eigen::Vector3f point = Eigen::Vector3f::Zero();
    std::vector<IkdNeighbour>* best = nullptr;
    float* bound2 = nullptr;
  };
  // KNearestInto for every walk, several at a time: the walks take turns, one
  // node each, and the nodes a walk goes to next are prefetched meanwhile, so
  // one walk's wait for memory overlaps the others' (the odometry's map is far
  // larger than the cache: a search on its own mostly waits). Each walk visits
  // its nodes in KNearestInto's order: the answers are the same.
  static void KNearestInterleaved(const std::vector<KnnWalk>& walks, size_t k);
  // KNearest for each query (outs[i] for queries[i]), interleaved.
  void KNearestBatch(const std::vector<Eigen::Vector3f>& queries, int k, std::vector<std::vector<IkdNeighbour>>* outs,
                     float max_distance_m = std::numeric_limits<float>::infinity()) const;
  // Every point within radius_m of `query` (distance ≤ radius_m), in tree order.
  void RadiusSearch(const Eigen::Vector3f& query, float radius_m, std::vector<IkdNeighbour>* out) const;
  // Every point inside `box`, in tree order (squared_distance_m2 is 0).
  void BoxSearch(const IkdBox& box, std::vector<IkdNeighbour>* out) const;

  // Points not deleted.
  size_t size() const;
  // Points held, deleted ones not yet rebuilt away included (as nodes or in buckets).
  size_t points_held() const;
  // Longest root-to-leaf path (nodes, a bucket counting as one); 0 when empty.
  int Height() const;
  // Every point not deleted, in tree order (squared_distance_m2 is 0).
  std::vector<IkdNeighbour> Points() const;
  const IkdTreeStats& stats() const { return stats_; }

 private:
  struct alignas(64) Node {
    Eigen::Vector3f point;
    Eigen::Vector3f box_min, box_max;  // of every point in the subtree, deleted ones included
    // Left holds coordinates ≤ split on `axis`, right ≥ split: the point's
    // coordinate when the node was made, kept apart from the point so that a
    // cube's point can be replaced in place (ReplaceInPlace).
    float split = 0;
    uint32_t tag = 0;
    int32_t left = -1, right = -1;
    uint32_t size = 1;     // points in the subtree (its own and its buckets')
    uint32_t invalid = 0;  // deleted points in the subtree
    uint8_t axis = 0;
    bool deleted = false;       // this node's point
    bool tree_deleted = false;  // the whole subtree; children may not carry the label yet
  };

  static constexpr int32_t kBucketBit = int32_t{1} << 30;
  // The bottom of the tree: up to kBucketPoints points side by side, searched
  // together. With a node per point down there, each point cost a cache miss:
  // on the odometry's 20k-point survey (1 thread, 2026-12-25) buckets of 8 /
  // 16 / 32 / 64 took kNN 18.2 -> 16.3 / 14.2 / 13.1 / 13.2 ms per scan and
  // insertion 8.6 -> 5.4 / 4.8 / 4.1 / 3.9 ms; the answers are the same.
  // A search reads the box, count and deleted bits first, so they share the
  // first cache line (with count and deleted after the tags, that line was a
  // miss of its own on every bucket a search scanned: the prefetch covers the
  // box and points only).
  struct alignas(64) Bucket {
    Eigen::Vector3f box_min, box_max;  // of its points, deleted ones included
    uint8_t count = 0;     // points held
    uint32_t deleted = 0;  // bit i: point i is deleted
    Eigen::Vector3f point[kBucketPoints];
    uint32_t tag[kBucketPoints];
  };

  int32_t NewNode(const Eigen::Vector3f& point, uint32_t tag);
  void PushDown(int32_t n);
  void Update(int32_t n);  // size, invalid and box from the children
  // Gathers the valid points of subtree n into points/tags and frees its nodes.
  void Collect(int32_t n, std::vector<Eigen::Vector3f>* points, std::vector<uint32_t>* tags);
  struct BuildItem {
    Eigen::Vector3f point;
    uint32_t tag;
    uint32_t index;  // position in the build's input, the tie-break
  };
  int32_t BuildRange(std::vector<BuildItem>& items, size_t begin, size_t end);
  int32_t BuildFrom(std::vector<Eigen::Vector3f>& points, std::vector<uint32_t>& tags);
  int32_t Rebuild(int32_t n, const Eigen::Vector3f* extra_point, uint32_t extra_tag);
  bool NeedsRebuild(uint32_t size, uint32_t largest_child, uint32_t invalid) const;
  int32_t InsertAt(int32_t n, const Eigen::Vector3f& point, uint32_t tag);
  int32_t DeleteAt(int32_t n, const IkdBox& box, size_t* count);
  size_t DeleteInTree(const IkdBox& box);  // DeleteBox without the cube index
  void DeletePoint(const Eigen::Vector3f& p);  // every point at exactly p
  // Puts `to` (and its tag) in the node of the point at exactly `from`, when
  // `to` lies on the same side as `from` of every split above it; false (the
  // tree unchanged) otherwise. One walk, no new node and no deleted one left.
  bool ReplaceInPlace(const Eigen::Vector3f& from, const Eigen::Vector3f& to, uint32_t tag);
  // DeletePoint in subtree n, walking down by the splits; returns the subtree's
  // (maybe rebuilt) root and adds the points deleted to *count.
  int32_t DeletePointAt(int32_t n, const Eigen::Vector3f& p, size_t* count);
  // Renumbers the nodes and buckets in depth-first order (the tree's shape unchanged).
  void Compact();

  // A subtree is a node index or, with kBucketBit set, a bucket's index.
  static bool IsBucket(int32_t n) { return (n & kBucketBit) != 0; }
  Bucket& BucketAt(int32_t n) { return buckets_[static_cast<size_t>(n & ~kBucketBit)]; }
  const Bucket& BucketAt(int32_t n) const { return buckets_[static_cast<size_t>(n & ~kBucketBit)]; }
  static_assert(kBucketPoints <= 32, "a bucket's deleted points are bits of a uint32_t");
  static bool Alive(const Bucket& b, int i) { return ((b.deleted >> i) & 1u) == 0; }
  static uint32_t AllOf(int count) { return count >= 32 ? ~0u : (1u << count) - 1u; }
  static uint32_t DeletedIn(const Bucket& b) { return static_cast<uint32_t>(__builtin_popcount(b.deleted)); }
  // Points held in subtree n (deleted ones included), and how many are deleted.
  uint32_t SizeOf(int32_t n) const {
    return n < 0 ? 0 : IsBucket(n) ? BucketAt(n).count : nodes_[static_cast<size_t>(n)].size;
  }
  uint32_t InvalidOf(int32_t n) const {
    return n < 0 ? 0 : IsBucket(n) ? DeletedIn(BucketAt(n)) : nodes_[static_cast<size_t>(n)].invalid;
  }
  bool AllDeleted(int32_t n) const {
    if (IsBucket(n)) return DeletedIn(BucketAt(n)) == BucketAt(n).count;
    return nodes_[n].tree_deleted || nodes_[n].invalid == nodes_[n].size;
  }
  const Eigen::Vector3f& BoxMin(int32_t n) const { return IsBucket(n) ? BucketAt(n).box_min : nodes_[n].box_min; }
  const Eigen::Vector3f& BoxMax(int32_t n) const { return IsBucket(n) ? BucketAt(n).box_max : nodes_[n].box_max; }
  int32_t NewBucket();
  void FreeBucket(int32_t n);
  static void AddToBucket(Bucket* b, const Eigen::Vector3f& point, uint32_t tag);
  int32_t InsertIntoBucket(int32_t n, const Eigen::Vector3f& point, uint32_t tag);
  // Deletes bucket n's points that `doomed` picks (adding them to *count);
  // returns the bucket, or -1 once it holds no living point (it is freed).
  template <class Doomed>
  int32_t DeleteInBucket(int32_t n, const Doomed& doomed, size_t* count);
  float BoxDistance2(int32_t n, const Eigen::Vector3f& q) const {
    const Eigen::Vector3f d = (BoxMin(n) - q).cwiseMax(q - BoxMax(n)).cwiseMax(0.0f);
    return d.squaredNorm();
  }
  // The pending subtrees of a k-nearest walk: each one's root and the squared
  // distance to its parent's splitting plane, a lower bound for all its
  // points. Two plain arrays (a std::vector of the pairs cost a call per push
  // and a load stalled on the pair's two stores per pop).
  class KnnStack {
   public:
    bool empty() const { return size_ == 0; }
    void Reset(int32_t root) {
      size_ = 0;
      Push(root, 0.0f);
    }
    void Push(int32_t node, float plane_d2) {
      if (size_ == node_.size()) {
        node_.resize(2 * size_ + 16);
        plane_d2_.resize(2 * size_ + 16);
      }
      node_[size_] = node;
      plane_d2_[size_] = plane_d2;
      ++size_;
    }
    // The top's node and plane distance, popped.
    int32_t Pop(float* plane_d2) {
      --size_;
      *plane_d2 = plane_d2_[size_];
      return node_[size_];
    }

   private:
    std::vector<int32_t> node_;
    std::vector<float> plane_d2_;
    size_t size_ = 0;
  };
  // One turn of a k-nearest walk: drops the pending subtrees the bound
  // prunes without a look, and looks at the first one it cannot. False when
  // the walk is done.
  bool KnnStep(const Eigen::Vector3f& q, size_t k, std::vector<IkdNeighbour>* best, float* bound2,
               KnnStack* pending) const;
  void Prefetch(int32_t n, bool whole) const;
  // A cube key's first slot in cubes_ (Fibonacci hashing).
  size_t CubeHome(uint64_t key) const {
    return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - cube_bits_));
  }
  void RadiusAt(int32_t n, const Eigen::Vector3f& q, float r2, std::vector<IkdNeighbour>* out) const;
  void BoxAt(int32_t n, const IkdBox& box, std::vector<IkdNeighbour>* out) const;
  void PointsAt(int32_t n, std::vector<IkdNeighbour>* out) const;
  int HeightAt(int32_t n) const;

  // The cube index of InsertDownsampled: per occupied cube its key, how many
  // points it holds and, when one, that point. While valid, every change keeps
  // it up to date; Build, a point beyond the key's range or a box delete
  // through a cube holding several points drop it, and the next
  // InsertDownsampled rebuilds it from the points.
  struct CubeSlot {
    uint64_t key = kNoCube;
    Eigen::Vector3f point = Eigen::Vector3f::Zero();
    uint32_t count = 0;
  };
  static constexpr uint64_t kNoCube = ~uint64_t{0};
  static bool CubeKey(const Eigen::Vector3f& p, float cube_m, uint64_t* key);
  // The cube's slot, added (count 0) when absent; may grow the table.
  CubeSlot& CubeAt(uint64_t key);
  // The points cube `key` holds (0 when it has no slot); never adds a slot.
  uint32_t CubeCount(uint64_t key) const;
  void IndexCubes(float cube_m);
  void ForgetCubes();
  void AddToCubes(const Eigen::Vector3f& p);

  IkdTreeOptions options_;
  std::vector<CubeSlot> cubes_;
  int cube_bits_ = 0;
  size_t cubes_used_ = 0;
  size_t crowded_cubes_ = 0;  // cubes holding more than one point
  float cube_m_ = 0;
  bool cubes_valid_ = false;
  bool cubes_failed_ = false;  // a point lay beyond the key's range: not retried until Build
  std::vector<Node> nodes_;
  std::vector<int32_t> free_;  // reusable node slots
  std::vector<Bucket> buckets_;
  std::vector<int32_t> free_buckets_;  // reusable bucket slots (indices, without kBucketBit)
  int32_t root_ = -1;
  IkdTreeStats stats_;
  size_t compacted_size_ = 0;  // points at the last full build
};

}  // namespace forestinv::odometry
