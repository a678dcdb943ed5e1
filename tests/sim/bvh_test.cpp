#include "forestinv/sim/bvh.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

std::vector<Aabb> RandomBoxes(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-50, 50), size(0.001f, 2.0f);
  std::vector<Aabb> boxes(n);
  for (Aabb& b : boxes) {
    const Eigen::Vector3f c(pos(rng), pos(rng), pos(rng) * 0.2f);
    const Eigen::Vector3f h(size(rng), size(rng), size(rng));
    b.min = c - h;
    b.max = c + h;
  }
  return boxes;
}

bool Contains(const BvhNode& n, const Aabb& b) {
  for (int k = 0; k < 3; ++k) {
    if (b.min[k] < n.bounds_min[k] || b.max[k] > n.bounds_max[k]) return false;
  }
  return true;
}

// Walks the tree checking the structural invariants; returns the number of
// primitives below `index`.
size_t CheckSubtree(const Bvh& bvh, const std::vector<Aabb>& boxes, uint32_t index,
                    int max_leaf_size) {
  const BvhNode& node = bvh.nodes[index];
  if (node.count > 0) {
    EXPECT_LE(node.count, static_cast<uint32_t>(max_leaf_size));
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      EXPECT_TRUE(Contains(node, boxes[bvh.primitive_order[i]])) << "leaf " << index;
    }
    return node.count;
  }
  EXPECT_LT(node.first + 1, bvh.nodes.size());
  EXPECT_GT(node.first, index) << "children come after their parent";
  for (uint32_t c = node.first; c <= node.first + 1; ++c) {
    Aabb child;
    child.min = Eigen::Vector3f(bvh.nodes[c].bounds_min);
    child.max = Eigen::Vector3f(bvh.nodes[c].bounds_max);
    EXPECT_TRUE(Contains(node, child)) << "child " << c << " of " << index;
  }
  return CheckSubtree(bvh, boxes, node.first, max_leaf_size) +
         CheckSubtree(bvh, boxes, node.first + 1, max_leaf_size);
}

TEST(BvhTest, EveryPrimitiveOnceInsideNestedBoxes) {
  const std::vector<Aabb> boxes = RandomBoxes(20000, 1);
  const Bvh bvh = BuildBvh(boxes, 4);
  ASSERT_EQ(bvh.primitive_order.size(), boxes.size());
  std::vector<int> seen(boxes.size(), 0);
  for (uint32_t p : bvh.primitive_order) ++seen.at(p);
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "primitive " << i;
  EXPECT_EQ(CheckSubtree(bvh, boxes, 0, 4), boxes.size());
  EXPECT_LT(bvh.nodes.size(), 2 * boxes.size());
  // SAH on uniform boxes should give a balanced-ish tree, far from the cap.
  EXPECT_LE(bvh.depth, 40);
}

TEST(BvhTest, BuildIsDeterministic) {
  const std::vector<Aabb> boxes = RandomBoxes(5000, 2);
  const Bvh a = BuildBvh(boxes);
  const Bvh b = BuildBvh(boxes);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(0, std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(BvhNode)));
  EXPECT_EQ(a.primitive_order, b.primitive_order);
}

TEST(BvhTest, CoincidentBoxesStillSplitIntoSmallLeaves) {
  std::vector<Aabb> boxes(1000);
  for (Aabb& b : boxes) {
    b.min = Eigen::Vector3f(1, 2, 3);
    b.max = Eigen::Vector3f(2, 3, 4);
  }
  const Bvh bvh = BuildBvh(boxes, 2);
  EXPECT_EQ(CheckSubtree(bvh, boxes, 0, 2), boxes.size());
  EXPECT_LE(bvh.depth, kBvhMaxDepth);
}

TEST(BvhTest, ExponentiallySpacedBoxesStayWithinTheDepthCap) {
  // Each box twice as far as the previous one: the worst case for SAH depth.
  std::vector<Aabb> boxes;
  for (int i = 0; i < 2000; ++i) {
    Aabb b;
    const float x = std::pow(1.02f, static_cast<float>(i));
    b.min = Eigen::Vector3f(x, 0, 0);
    b.max = Eigen::Vector3f(x + 0.01f, 0.01f, 0.01f);
    boxes.push_back(b);
  }
  const Bvh bvh = BuildBvh(boxes, 1);
  EXPECT_EQ(CheckSubtree(bvh, boxes, 0, 1), boxes.size());
  EXPECT_LE(bvh.depth, kBvhMaxDepth);
}

TEST(BvhTest, EmptyInputAndBadLeafSize) {
  EXPECT_TRUE(BuildBvh({}).nodes.empty());
  EXPECT_THROW(BuildBvh(RandomBoxes(3, 3), 0), Error);
  EXPECT_THROW(BuildBvh(RandomBoxes(3, 3), 17), Error);
}

}  // namespace
}  // namespace forestinv::sim
