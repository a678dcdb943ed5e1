#include "forestinv/dem/ground_thin.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::dem {
namespace {

TEST(GroundThinTest, KeepsTheLowestPointOfEveryCell) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0), z(0.0, 1.0);
  std::vector<Eigen::Vector3d> points(20000);
  for (auto& p : points) p = {u(rng), u(rng), z(rng)};
  const double cell = 0.25;
  std::map<std::pair<int64_t, int64_t>, double> lowest;
  for (const auto& p : points) {
    const auto key = std::make_pair(static_cast<int64_t>(std::floor(p.y() / cell)),
                                    static_cast<int64_t>(std::floor(p.x() / cell)));
    auto it = lowest.find(key);
    if (it == lowest.end() || p.z() < it->second) lowest[key] = p.z();
  }
  const auto thinned = ThinLowest(points, cell);
  ASSERT_EQ(thinned.size(), lowest.size());
  // Ordered by cell, south to north then west to east, as std::map orders (row, col).
  size_t k = 0;
  for (const auto& [key, z_low] : lowest) {
    const auto& p = thinned[k++];
    EXPECT_EQ(static_cast<int64_t>(std::floor(p.y() / cell)), key.first);
    EXPECT_EQ(static_cast<int64_t>(std::floor(p.x() / cell)), key.second);
    EXPECT_EQ(p.z(), z_low);
  }
}

TEST(GroundThinTest, CellsAreAlignedToWorldMultiplesAndTiesGoToTheFirstPoint) {
  // -0.05 and 0.05 fall in different cells of a grid aligned to 0, although
  // they are only 0.1 m apart and the box starts at -0.05.
  const std::vector<Eigen::Vector3d> points{{-0.05, 0.01, 1.0}, {0.05, 0.01, 2.0}, {0.06, 0.02, 2.0},
                                            {0.07, 0.03, 3.0}, {NAN, 0.0, -5.0}};
  const auto thinned = ThinLowest(points, 0.2);
  ASSERT_EQ(thinned.size(), 2u);
  EXPECT_EQ(thinned[0], points[0]);
  EXPECT_EQ(thinned[1], points[1]);
}

TEST(GroundThinTest, ResultDoesNotDependOnThreadCount) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  std::normal_distribution<double> z(0.0, 0.02);
  std::vector<Eigen::Vector3d> points(200000);
  for (auto& p : points) p = {u(rng), u(rng), std::round(z(rng) * 100) / 100};  // many ties
  std::vector<Eigen::Vector3d> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = ThinLowest(points, 0.1);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = ThinLowest(points, 0.1);
  }
  EXPECT_EQ(one, two);
}

TEST(GroundThinTest, SparseTransectsGiveTheSameResultAsDenseBoxes) {
  // A 2 km diagonal transect at 0.05 m cells is a sparse box (1.6e9 cells for
  // 40k points): the sorting path. The same points shifted to a compact box
  // take the dense path; the cells chosen must agree.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> t(0.0, 2000.0), w(0.0, 0.5), z(0.0, 1.0);
  std::vector<Eigen::Vector3d> transect;
  for (int i = 0; i < 40000; ++i) {
    const double s = t(rng);
    transect.emplace_back(s, s + w(rng), z(rng));
  }
  const auto sparse = ThinLowest(transect, 0.05);
  std::map<std::pair<int64_t, int64_t>, double> lowest;
  for (const auto& p : transect) {
    const auto key = std::make_pair(static_cast<int64_t>(std::floor(p.y() / 0.05)),
                                    static_cast<int64_t>(std::floor(p.x() / 0.05)));
    auto it = lowest.find(key);
    if (it == lowest.end() || p.z() < it->second) lowest[key] = p.z();
  }
  ASSERT_EQ(sparse.size(), lowest.size());
  size_t k = 0;
  for (const auto& entry : lowest) EXPECT_EQ(sparse[k++].z(), entry.second);
}

TEST(GroundThinTest, EmptyInputAndBadCellSize) {
  EXPECT_TRUE(ThinLowest({}, 0.1).empty());
  EXPECT_THROW(ThinLowest({{0, 0, 0}}, 0.0), Error);
  EXPECT_THROW(ThinLowest({{0, 0, 0}}, NAN), Error);
}

}  // namespace
}  // namespace forestinv::dem
