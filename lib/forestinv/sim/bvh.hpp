#pragma once
// A bounding volume hierarchy over axis-aligned boxes, built with the binned
// surface-area heuristic (Wald 2007, "On fast construction of SAH-based
// bounding volume hierarchies"). The build only sees boxes; what the boxes
// bound (triangles, spheres) and how rays meet them is the caller's business
// (ray_caster.cpp). The build is sequential and therefore deterministic: the
// same boxes give the same node array on every machine and thread count.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace forestinv::sim {

struct Aabb {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-std::numeric_limits<float>::max());

  void Grow(const Eigen::Vector3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void Grow(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool Empty() const { return (max.array() < min.array()).any(); }
  // Half the surface area: the SAH only needs ratios.
  float HalfArea() const {
    if (Empty()) return 0.0f;
    const Eigen::Vector3f e = max - min;
    return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
  }
};

// 32 bytes, so two siblings share one cache line when the array is aligned.
struct BvhNode {
  float bounds_min[3];
  // Leaf: first index into Bvh::primitive_order. Interior: index of the left
  // child; the right child is left + 1.
  uint32_t first;
  float bounds_max[3];
  uint32_t count;  // primitives in a leaf; 0 marks an interior node
};
static_assert(sizeof(BvhNode) == 32, "BvhNode is meant to be 32 bytes");

struct Bvh {
  std::vector<BvhNode> nodes;             // nodes[0] is the root (when not empty)
  std::vector<uint32_t> primitive_order;  // leaf ranges index this; values index the input boxes
  int depth = 0;                          // longest root-to-leaf path (root = 1)
};

// No root-to-leaf path is longer than this, so traversal can use a fixed stack:
// past kBvhSahDepth levels the build switches from SAH to median splits, which
// halve the primitive count at every level.
inline constexpr int kBvhSahDepth = 64;
inline constexpr int kBvhMaxDepth = kBvhSahDepth + 33;

// Builds the hierarchy over `boxes` (one per primitive, none empty). Leaves
// hold at most `max_leaf_size` (1..16) primitives.
Bvh BuildBvh(const std::vector<Aabb>& boxes, int max_leaf_size = 8);

}  // namespace forestinv::sim
