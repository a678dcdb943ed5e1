#include "forestinv/sim/bvh.hpp"

#include <algorithm>
#include <array>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

constexpr int kNumBins = 16;
// SAH costs relative to one primitive test. A node visit is dearer than its
// two box tests suggest: on a scene of a million primitives it is usually a
// cache miss, while the primitives of a leaf sit together in memory. Costing
// it at four tests gives leaves of ~4-8 primitives and a third of the nodes
// of a cost-1 tree, and casts measured ~10 % faster on the forest bench.
constexpr float kTraversalCost = 4.0f;
constexpr float kIntersectionCost = 1.0f;

struct Bin {
  Aabb box;
  uint32_t count = 0;
};

struct Split {
  int axis = -1;
  int bin = 0;  // primitives in bins < bin go left
  float cost = std::numeric_limits<float>::max();
};

struct WorkItem {
  uint32_t node;
  uint32_t begin, end;  // range of primitive_order
  int depth;
};

void StoreBounds(const Aabb& box, BvhNode* node) {
  for (int k = 0; k < 3; ++k) {
    node->bounds_min[k] = box.min[k];
    node->bounds_max[k] = box.max[k];
  }
}

// Bin index of a centroid along `axis`; the scale maps the centroid extent
// onto [0, kNumBins) with the top edge folded into the last bin.
int BinOf(float c, float lo, float scale) {
  const int b = static_cast<int>((c - lo) * scale);
  return std::min(std::max(b, 0), kNumBins - 1);
}

class Builder {
 public:
  Builder(const std::vector<Aabb>& boxes, int max_leaf_size)
      : boxes_(boxes), max_leaf_size_(static_cast<uint32_t>(max_leaf_size)) {
    centroids_.reserve(boxes.size());
    for (const Aabb& b : boxes) centroids_.push_back(0.5f * (b.min + b.max));
  }

  Bvh Run() {
    Bvh bvh;
    const auto n = static_cast<uint32_t>(boxes_.size());
    if (n == 0) return bvh;
    bvh.primitive_order.resize(n);
    for (uint32_t i = 0; i < n; ++i) bvh.primitive_order[i] = i;
    // A binary tree with leaves of >= 1 primitive has < 2n nodes.
    bvh.nodes.reserve(2 * static_cast<size_t>(n));
    bvh.nodes.push_back(BvhNode{});
    std::vector<WorkItem> stack{{0, 0, n, 1}};
    while (!stack.empty()) {
      const WorkItem item = stack.back();
      stack.pop_back();
      bvh.depth = std::max(bvh.depth, item.depth);
      uint32_t* order = bvh.primitive_order.data();
      Aabb box, centroid_box;
      for (uint32_t i = item.begin; i < item.end; ++i) {
        box.Grow(boxes_[order[i]]);
        centroid_box.Grow(centroids_[order[i]]);
      }
      StoreBounds(box, &bvh.nodes[item.node]);
      const uint32_t count = item.end - item.begin;
      uint32_t mid = item.begin;
      if (count > 1) mid = Partition(order, item, box, centroid_box);
      if (mid == item.begin) {  // leaf
        bvh.nodes[item.node].first = item.begin;
        bvh.nodes[item.node].count = count;
        continue;
      }
      const auto left = static_cast<uint32_t>(bvh.nodes.size());
      bvh.nodes.push_back(BvhNode{});
      bvh.nodes.push_back(BvhNode{});
      bvh.nodes[item.node].first = left;
      bvh.nodes[item.node].count = 0;
      // Right pushed first so the left subtree is laid out right after its
      // parent's children: depth-first order keeps near nodes near in memory.
      stack.push_back({left + 1, mid, item.end, item.depth + 1});
      stack.push_back({left, item.begin, mid, item.depth + 1});
    }
    return bvh;
  }

 private:
  // Reorders order[begin, end) and returns the split point, or `begin` when
  // the range should stay a leaf.
  uint32_t Partition(uint32_t* order, const WorkItem& item, const Aabb& box,
                     const Aabb& centroid_box) {
    const uint32_t count = item.end - item.begin;
    const Eigen::Vector3f extent = centroid_box.max - centroid_box.min;
    if (item.depth >= kBvhSahDepth || extent.maxCoeff() <= 0.0f) {
      return count > max_leaf_size_ ? MedianSplit(order, item, extent) : item.begin;
    }
    const Split split = BestSplit(order, item, centroid_box);
    const float leaf_cost = kIntersectionCost * static_cast<float>(count);
    const float split_cost = kTraversalCost + split.cost / std::max(box.HalfArea(), 1e-30f);
    if (split.axis < 0 || (count <= max_leaf_size_ && leaf_cost <= split_cost)) {
      return count > max_leaf_size_ ? MedianSplit(order, item, extent) : item.begin;
    }
    const int axis = split.axis;
    const float lo = centroid_box.min[axis];
    const float scale = kNumBins / extent[axis];
    uint32_t* mid = std::partition(order + item.begin, order + item.end, [&](uint32_t p) {
      return BinOf(centroids_[p][axis], lo, scale) < split.bin;
    });
    return static_cast<uint32_t>(mid - order);
  }

  // The cheapest of the kNumBins - 1 planes on each axis, by SAH cost without
  // the constant traversal term and the division by the parent's area.
  Split BestSplit(const uint32_t* order, const WorkItem& item, const Aabb& centroid_box) const {
    Split best;
    const Eigen::Vector3f extent = centroid_box.max - centroid_box.min;
    for (int axis = 0; axis < 3; ++axis) {
      if (extent[axis] <= 0.0f) continue;
      std::array<Bin, kNumBins> bins;
      const float lo = centroid_box.min[axis];
      const float scale = kNumBins / extent[axis];
      for (uint32_t i = item.begin; i < item.end; ++i) {
        Bin& bin = bins[BinOf(centroids_[order[i]][axis], lo, scale)];
        bin.box.Grow(boxes_[order[i]]);
        ++bin.count;
      }
      // right_cost[b]: area × count of everything in bins >= b.
      std::array<float, kNumBins> right_cost{};
      std::array<uint32_t, kNumBins> right_count{};
      Aabb right;
      uint32_t right_n = 0;
      for (int b = kNumBins - 1; b > 0; --b) {
        right.Grow(bins[b].box);
        right_n += bins[b].count;
        right_cost[b] = right.HalfArea() * static_cast<float>(right_n);
        right_count[b] = right_n;
      }
      Aabb left;
      uint32_t left_n = 0;
      for (int b = 1; b < kNumBins; ++b) {
        left.Grow(bins[b - 1].box);
        left_n += bins[b - 1].count;
        if (left_n == 0 || right_count[b] == 0) continue;
        const float cost =
            kIntersectionCost * (left.HalfArea() * static_cast<float>(left_n) + right_cost[b]);
        if (cost < best.cost) best = Split{axis, b, cost};
      }
    }
    return best;
  }

  // Halves the range by centroid along the widest centroid axis (any order
  // when the centroids coincide). Used where SAH gives up or gets too deep.
  uint32_t MedianSplit(uint32_t* order, const WorkItem& item, const Eigen::Vector3f& extent) const {
    int axis = 0;
    extent.maxCoeff(&axis);
    const uint32_t mid = item.begin + (item.end - item.begin) / 2;
    std::nth_element(order + item.begin, order + mid, order + item.end,
                     [&](uint32_t a, uint32_t b) {
                       // Ties broken by index so the result is fully specified.
                       const float ca = centroids_[a][axis], cb = centroids_[b][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
    return mid;
  }

  const std::vector<Aabb>& boxes_;
  const uint32_t max_leaf_size_;
  std::vector<Eigen::Vector3f> centroids_;
};

}  // namespace

Bvh BuildBvh(const std::vector<Aabb>& boxes, int max_leaf_size) {
  if (max_leaf_size < 1 || max_leaf_size > 16) {
    throw Error("BuildBvh: max_leaf_size must be in 1..16 (got " + std::to_string(max_leaf_size) +
                ")");
  }
  if (boxes.size() >= (1u << 31)) throw Error("BuildBvh: too many primitives");
  return Builder(boxes, max_leaf_size).Run();
}

}  // namespace forestinv::sim
