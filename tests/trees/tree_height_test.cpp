// Tree heights from crown points given to the nearest stem axis: percentile,
// assignment along a leaning axis, radius limit, fallbacks, errors and
// thread-count independence.
#include "forestinv/trees/tree_height.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TreeHeightTest, PercentileInterpolatesBetweenOrderStatistics) {
  std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_EQ(Percentile(&v, 100), 5);
  EXPECT_EQ(Percentile(&v, 50), 3);
  EXPECT_DOUBLE_EQ(Percentile(&v, 87.5), 4.5);
  std::vector<double> one{7};
  EXPECT_EQ(Percentile(&one, 99.5), 7);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(Percentile(&none, 50)));
}

// A map on flat ground (height_m = z): stems as vertical point columns, crowns
// as cones of points around an apex.
class Forest {
 public:
  PointCloud map;
  std::vector<StemPoints> stems;
  std::vector<StemFit> fits;
  std::vector<uint32_t> crown;

  Forest() { map.AddField("height_m", FieldType::kFloat32); }
  int AddStem(const Eigen::Vector3d& base, const Eigen::Vector3d& direction) {
    StemPoints s;
    s.tree_id = static_cast<int32_t>(stems.size()) + 1;
    for (int i = 0; i < 50; ++i) {
      s.point_indices.push_back(Add(base + 0.05 * i * direction.normalized()));
    }
    stems.push_back(s);
    StemFit f;
    f.tree_id = s.tree_id;
    f.base_m = base;
    f.axis_direction = direction.normalized();
    fits.push_back(f);
    return static_cast<int>(stems.size()) - 1;
  }
  // A crown: n points on a cone with its apex at `top`, radius `radius` at depth `depth`.
  void AddCrown(const Eigen::Vector3d& top, double radius, double depth, int n, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < n; ++i) {
      const double f = std::sqrt(u(*rng));  // uniform over the cone's surface
      const double a = 2 * kPi * u(*rng);
      crown.push_back(
          Add(top + Eigen::Vector3d(f * radius * std::cos(a), f * radius * std::sin(a), -f * depth)));
    }
  }
  uint32_t Add(const Eigen::Vector3d& p) {
    map.xyz.push_back(p);
    map.FindField("height_m")->values.push_back(p.z());
    return static_cast<uint32_t>(map.size() - 1);
  }
};

TEST(TreeHeightTest, TwoTreesTheirCrownsAndAStrayPoint) {
  Forest f;
  std::mt19937_64 rng(1);
  f.AddStem({0, 0, 0}, {0, 0, 1});
  f.AddStem({3, 0, 0}, {0, 0, 1});
  f.AddCrown({0, 0, 12}, 1.4, 6, 4000, &rng);
  f.AddCrown({3, 0, 17}, 1.4, 8, 4000, &rng);
  f.crown.push_back(f.Add({0.2, 0.1, 40}));  // a bird
  const auto heights = EstimateTreeHeights(f.map, f.stems, f.fits, f.crown, config::FitDbhOptions());
  ASSERT_EQ(heights.size(), 2u);
  EXPECT_EQ(heights[0].tree_id, 1);
  EXPECT_EQ(heights[0].num_points, 50);
  EXPECT_EQ(heights[0].num_crown_points, 4001);
  EXPECT_EQ(heights[1].num_crown_points, 4000);
  // The 99.5th percentile of points spread over a cone's surface sits ~7 % of
  // the crown depth below the apex.
  EXPECT_NEAR(heights[0].height_m, 12 - 0.07 * 6, 0.15);
  EXPECT_NEAR(heights[1].height_m, 17 - 0.07 * 8, 0.15);
  config::FitDbhOptions max;
  max.height_percentile = 100;
  EXPECT_EQ(EstimateTreeHeights(f.map, f.stems, f.fits, f.crown, max)[0].height_m, 40);
}

// A stem leaning 12° carries its crown 2.5–3.2 m sideways at 12–15 m: the
// crown is nearer the upright neighbour's base (5.5 m away) than its own, but
// within 1 m of its own axis.
TEST(TreeHeightTest, CrownFollowsTheLeaningAxis) {
  Forest f;
  std::mt19937_64 rng(2);
  const double lean = 12 * kPi / 180;
  f.AddStem({0, 0, 0}, {std::sin(lean), 0, std::cos(lean)});
  f.AddStem({5.5, 0, 0}, {0, 0, 1});
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const double z = 12 + 3 * u(rng), r = std::sqrt(u(rng)), a = 2 * kPi * u(rng);
    f.crown.push_back(f.Add({z * std::tan(lean) + r * std::cos(a), r * std::sin(a), z}));
  }
  const auto axes = StemAxisPositions(f.map, f.stems, f.fits);
  const auto owner = AssignCrownPoints(f.map, f.crown, axes, 4.0);
  int mine = 0, nearer_other_base = 0;
  for (size_t k = 0; k < owner.size(); ++k) {
    mine += owner[k] == 0 ? 1 : 0;
    const Eigen::Vector2d p = f.map.xyz[f.crown[k]].head<2>();
    nearer_other_base += (p - Eigen::Vector2d(5.5, 0)).norm() < p.norm() ? 1 : 0;
  }
  EXPECT_EQ(mine, 2000);
  EXPECT_GT(nearer_other_base, 1000);  // a vertical-axis assignment would give these away
}

TEST(TreeHeightTest, PointsBeyondTheCrownRadiusBelongToNoTree) {
  Forest f;
  f.AddStem({0, 0, 0}, {0, 0, 1});
  f.crown.push_back(f.Add({3.9, 0, 10}));
  f.crown.push_back(f.Add({4.1, 0, 10}));
  const auto owner = AssignCrownPoints(f.map, f.crown, StemAxisPositions(f.map, f.stems, f.fits), 4.0);
  EXPECT_EQ(owner, (std::vector<int>{0, -1}));
}

// A stem whose fit found no axis still collects its crown: vertical through its points.
TEST(TreeHeightTest, StemWithoutAxisUsesItsPoints) {
  Forest f;
  f.AddStem({5, 5, 0}, {0, 0, 1});
  f.fits[0].base_m = Eigen::Vector3d::Constant(std::nan(""));
  const auto axes = StemAxisPositions(f.map, f.stems, f.fits);
  EXPECT_NEAR((axes[0].base_m - Eigen::Vector3d(5, 5, 0)).norm(), 0, 1e-9);
  EXPECT_EQ(axes[0].direction, Eigen::Vector3d::UnitZ());
}

TEST(TreeHeightTest, SameOwnersForAnyThreadCount) {
  Forest f;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 30; ++i) {
    f.AddStem({2.0 * (i % 6), 2.5 * (i / 6), 0}, {0.02 * (i % 3), 0.01 * (i % 4), 1});
    f.AddCrown({2.0 * (i % 6), 2.5 * (i / 6), 10.0 + i % 7}, 2.0, 5, 500, &rng);
  }
  const auto axes = StemAxisPositions(f.map, f.stems, f.fits);
  std::vector<int> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = AssignCrownPoints(f.map, f.crown, axes, 3.0);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = AssignCrownPoints(f.map, f.crown, axes, 3.0);
  }
  EXPECT_EQ(one, two);
  // Brute force agrees.
  for (size_t k = 0; k < f.crown.size(); ++k) {
    const Eigen::Vector3d p = f.map.xyz[f.crown[k]];
    double best = 9.0;
    int best_s = -1;
    for (size_t s = 0; s < axes.size(); ++s) {
      const Eigen::Vector2d a =
          axes[s].base_m.head<2>() + p.z() * axes[s].direction.head<2>() / axes[s].direction.z();
      const double d2 = (p.head<2>() - a).squaredNorm();
      if (d2 < best) {
        best = d2;
        best_s = static_cast<int>(s);
      }
    }
    EXPECT_EQ(one[k], best_s) << k;
  }
}

TEST(TreeHeightTest, ErrorsNameTheProblem) {
  Forest f;
  f.AddStem({0, 0, 0}, {0, 0, 1});
  std::vector<StemFit> no_fits;
  EXPECT_THROW(EstimateTreeHeights(f.map, f.stems, no_fits, f.crown, config::FitDbhOptions()), Error);
  EXPECT_THROW(AssignCrownPoints(f.map, {99999}, StemAxisPositions(f.map, f.stems, f.fits), 4.0), Error);
  f.map.RemoveField("height_m");
  try {
    EstimateTreeHeights(f.map, f.stems, f.fits, f.crown, config::FitDbhOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("height_m"));
  }
}

}  // namespace
}  // namespace forestinv::trees
