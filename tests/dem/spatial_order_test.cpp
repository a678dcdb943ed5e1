#include "forestinv/dem/spatial_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>

namespace forestinv::dem {
namespace {

TEST(SpatialOrderTest, HilbertIndexVisitsEveryCellOnceThroughNeighbours) {
  for (int order = 1; order <= 6; ++order) {
    const uint32_t side = 1u << order;
    std::vector<std::pair<int, int>> cell_at(side * side, {-1, -1});
    for (uint32_t x = 0; x < side; ++x) {
      for (uint32_t y = 0; y < side; ++y) {
        const uint64_t d = HilbertIndex(x, y, order);
        ASSERT_LT(d, uint64_t{side} * side);
        ASSERT_EQ(cell_at[d].first, -1) << "index " << d << " used twice";
        cell_at[d] = {static_cast<int>(x), static_cast<int>(y)};
      }
    }
    // A Hilbert curve moves one cell at a time and starts at the origin.
    EXPECT_EQ(cell_at[0], std::make_pair(0, 0));
    for (size_t d = 1; d < cell_at.size(); ++d) {
      const int step = std::abs(cell_at[d].first - cell_at[d - 1].first) +
                       std::abs(cell_at[d].second - cell_at[d - 1].second);
      ASSERT_EQ(step, 1) << "order " << order << " index " << d;
    }
    EXPECT_EQ(cell_at.back(), std::make_pair(static_cast<int>(side - 1), 0));
  }
}

std::vector<GridPoint> RandomPoints(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int64_t> coord(0, 1000000);
  std::vector<GridPoint> points(n);
  for (GridPoint& p : points) p = {coord(rng), coord(rng)};
  return points;
}

double MeanStep(const std::vector<GridPoint>& points, const std::vector<uint32_t>& order, size_t begin,
                size_t end) {
  double sum = 0;
  for (size_t k = begin + 1; k < end; ++k) {
    const GridPoint& a = points[order[k - 1]];
    const GridPoint& b = points[order[k]];
    sum += std::hypot(double(a.x - b.x), double(a.y - b.y));
  }
  return sum / static_cast<double>(end - begin - 1);
}

TEST(SpatialOrderTest, BrioIsADeterministicPermutationWithSpatiallyCoherentRounds) {
  const std::vector<GridPoint> points = RandomPoints(10000, 3);
  const std::vector<uint32_t> order = BrioOrder(points, 1);
  std::vector<uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
  EXPECT_EQ(BrioOrder(points, 1), order);
  EXPECT_NE(BrioOrder(points, 2), order);
  // The last round (second half) follows a Hilbert curve: consecutive points
  // are close, where a random order steps ~half the box (5e5) on average.
  const double coherent = MeanStep(points, order, 5000, 10000);
  EXPECT_LT(coherent, 3e4);
  std::vector<uint32_t> identity(points.size());
  for (size_t i = 0; i < identity.size(); ++i) identity[i] = static_cast<uint32_t>(i);
  EXPECT_GT(MeanStep(points, identity, 5000, 10000), 3e5);
}

TEST(SpatialOrderTest, BrioHandlesTinyAndDegenerateInputs) {
  EXPECT_TRUE(BrioOrder({}, 1).empty());
  EXPECT_EQ(BrioOrder({{5, 5}}, 1), std::vector<uint32_t>{0});
  const std::vector<GridPoint> same(100, GridPoint{7, 7});
  EXPECT_EQ(BrioOrder(same, 1).size(), 100u);
}

}  // namespace
}  // namespace forestinv::dem
