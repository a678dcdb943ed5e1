#include "forestinv/dem/point_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::dem {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) q = {u(rng), u(rng), u(rng)};
  return p;
}

TEST(PointGridTest, RadiusQueryMatchesBruteForce) {
  const auto points = RandomPoints(3000, 1);
  const PointGrid grid(points, 0.4);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int k = 0; k < 200; ++k) {
    const double x = u(rng), y = u(rng), r = 0.1 + 0.01 * k;
    std::vector<size_t> found;
    grid.ForEachWithin(x, y, r, [&](size_t i) { found.push_back(i); });
    std::sort(found.begin(), found.end());
    std::vector<size_t> expected;
    for (size_t i = 0; i < points.size(); ++i) {
      if (std::hypot(points[i].x() - x, points[i].y() - y) <= r) expected.push_back(i);
    }
    ASSERT_EQ(found, expected) << "query " << k;
  }
}

TEST(PointGridTest, NearestMatchesBruteForceWithinTheLimit) {
  const auto points = RandomPoints(500, 3);
  const PointGrid grid(points, 0.25);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (int k = 0; k < 500; ++k) {
    const double x = u(rng), y = u(rng), limit = 1.5;
    double best = INFINITY;
    int64_t best_i = -1;
    for (size_t i = 0; i < points.size(); ++i) {
      const double d = std::hypot(points[i].x() - x, points[i].y() - y);
      if (d <= limit && d < best) best = d, best_i = static_cast<int64_t>(i);
    }
    double d = 0;
    ASSERT_EQ(grid.Nearest(x, y, limit, &d), best_i) << "query " << k;
    if (best_i >= 0) {
      EXPECT_DOUBLE_EQ(d, best);
    } else {
      EXPECT_TRUE(std::isinf(d));
    }
  }
}

TEST(PointGridTest, EmptyGridsAndFarQueriesFindNothing) {
  const std::vector<Eigen::Vector3d> none;
  const PointGrid empty(none, 1.0);
  double d = 0;
  EXPECT_EQ(empty.Nearest(0, 0, 10, &d), -1);
  int calls = 0;
  empty.ForEachWithin(0, 0, 10, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  const std::vector<Eigen::Vector3d> one{{1, 1, 0}};
  const PointGrid grid(one, 1.0);
  EXPECT_EQ(grid.Nearest(1e15, -1e15, 5, &d), -1);
  EXPECT_EQ(grid.Nearest(1.5, 1.0, 0.6, &d), 0);
  EXPECT_DOUBLE_EQ(d, 0.5);
  EXPECT_THROW(PointGrid(one, 0.0), Error);
}

TEST(PointGridTest, HugeBoxesGetCoarserCells) {
  const std::vector<Eigen::Vector3d> corners{{0, 0, 0}, {1e5, 1e5, 0}};
  const PointGrid grid(corners, 0.01);  // 10^14 cells asked for
  EXPECT_GT(grid.cell_size_m(), 10.0);
  double d = 0;
  EXPECT_EQ(grid.Nearest(1e5 - 1, 1e5, 2, &d), 1);
}

}  // namespace
}  // namespace forestinv::dem
