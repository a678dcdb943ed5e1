#include "forestinv/trees/spatial_grid.hpp"

#include <gtest/gtest.h>

#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(size_t n, const Eigen::Vector3d& offset, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.0, 2.0);
  std::vector<Eigen::Vector3d> out(n);
  for (auto& p : out) p = offset + Eigen::Vector3d(u(*rng), u(*rng), 0.5 * u(*rng));
  return out;
}

std::vector<uint32_t> BruteForce(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& q, double r) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < points.size(); ++i) {
    if ((points[i] - q).norm() <= r) out.push_back(static_cast<uint32_t>(i));
  }
  return out;
}

TEST(SpatialGridTest, RadiusSearchEqualsBruteForceForRadiiBelowAndAboveTheCell) {
  std::mt19937_64 rng(7);
  // Georeferenced-sized coordinates, as maps in UTM have.
  const Eigen::Vector3d offset(612345.0, 6712345.0, 150.0);
  const auto points = RandomPoints(3000, offset, &rng);
  const SpatialGrid grid(points, 0.1);
  EXPECT_EQ(grid.size(), points.size());
  std::uniform_real_distribution<double> u(-0.2, 2.2);
  size_t found = 0;
  for (double radius : {0.0, 0.03, 0.1, 0.17, 0.35}) {
    for (int q = 0; q < 200; ++q) {
      // Half the queries are data points (which find themselves), half anywhere near.
      const Eigen::Vector3d query =
          q % 2 == 0 ? points[static_cast<size_t>(q) * 7] : offset + Eigen::Vector3d(u(rng), u(rng), 0.5 * u(rng));
      const auto expected = BruteForce(points, query, radius);
      EXPECT_EQ(grid.RadiusSearch(query, radius), expected) << "radius " << radius << " query " << q;
      found += expected.size();
    }
  }
  EXPECT_GT(found, 10000u);  // the comparison is not between empty lists
}

TEST(SpatialGridTest, ForEachWithinReportsSquaredDistancesAndStopsWhenAsked) {
  std::mt19937_64 rng(3);
  const auto points = RandomPoints(500, Eigen::Vector3d::Zero(), &rng);
  const SpatialGrid grid(points, 0.25);
  const Eigen::Vector3d q(1, 1, 0.5);
  size_t calls = 0;
  grid.ForEachWithin(q, 0.5, [&](uint32_t i, double d2) {
    EXPECT_NEAR(d2, (points[i] - q).squaredNorm(), 1e-12);
    ++calls;
  });
  EXPECT_EQ(calls, BruteForce(points, q, 0.5).size());
  ASSERT_GT(calls, 3u);
  size_t stopped = 0;
  grid.ForEachWithin(q, 0.5, [&](uint32_t, double) { return ++stopped < 3; });
  EXPECT_EQ(stopped, 3u);
}

TEST(SpatialGridTest, OrderIsAPermutationAndTheSameForTheSameInput) {
  std::mt19937_64 rng(5);
  const auto points = RandomPoints(1000, Eigen::Vector3d::Zero(), &rng);
  const SpatialGrid a(points, 0.1), b(points, 0.1);
  EXPECT_EQ(a.order(), b.order());
  std::vector<uint32_t> sorted = a.order();
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 0; i < sorted.size(); ++i) ASSERT_EQ(sorted[i], i);
}

TEST(SpatialGridTest, EmptyGridsFarQueriesAndDuplicates) {
  const SpatialGrid empty(std::vector<Eigen::Vector3d>{}, 0.1);
  EXPECT_TRUE(empty.RadiusSearch(Eigen::Vector3d::Zero(), 1.0).empty());
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 2, 3));
  const SpatialGrid grid(same, 0.1);
  EXPECT_EQ(grid.RadiusSearch(Eigen::Vector3d(1, 2, 3), 0.0).size(), 5u);
  EXPECT_TRUE(grid.RadiusSearch(Eigen::Vector3d(1e12, -1e12, 0), 1.0).empty());
  EXPECT_EQ(grid.RadiusSearch(Eigen::Vector3d(1e3, 2, 3), 1e4).size(), 5u);
  EXPECT_TRUE(grid.RadiusSearch(Eigen::Vector3d(1, 2, 3), -1.0).empty());
}

TEST(SpatialGridTest, RejectsBadCellsNonFinitePointsAndHugeExtents) {
  const std::vector<Eigen::Vector3d> one{Eigen::Vector3d::Zero()};
  EXPECT_THROW(SpatialGrid(one, 0.0), Error);
  EXPECT_THROW(SpatialGrid(one, -1.0), Error);
  EXPECT_THROW(SpatialGrid(one, NAN), Error);
  EXPECT_THROW(SpatialGrid({Eigen::Vector3d(NAN, 0, 0)}, 0.1), Error);
  EXPECT_THROW(SpatialGrid({Eigen::Vector3d::Zero(), Eigen::Vector3d(1e6, 0, 0)}, 0.1), Error);
}

}  // namespace
}  // namespace forestinv::trees
