#include "forestinv/sim/placement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace forestinv::sim {
namespace {

config::SceneOptions Hectare(const std::string& placement) {
  config::SceneOptions o;
  o.plot_size_x_m = 100;
  o.plot_size_y_m = 100;
  o.density_stems_per_ha = 400;
  o.min_spacing_m = 1.0;
  o.placement = placement;
  return o;
}

double NearestNeighbour(const std::vector<Eigen::Vector2d>& pts, size_t i) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < pts.size(); ++j) {
    if (j != i) best = std::min(best, (pts[i] - pts[j]).norm());
  }
  return best;
}

// Clark–Evans aggregation index: mean nearest-neighbour distance over its
// expectation 0.5/√λ for complete spatial randomness (≈1 random, <1
// clustered, >1 regular). Edge effects bias it up slightly on a 1 ha plot.
double ClarkEvans(const std::vector<Eigen::Vector2d>& pts, double area_m2) {
  double sum = 0;
  for (size_t i = 0; i < pts.size(); ++i) sum += NearestNeighbour(pts, i);
  return (sum / pts.size()) / (0.5 / std::sqrt(pts.size() / area_m2));
}

void ExpectInsideAndSpaced(const std::vector<Eigen::Vector2d>& pts, const config::SceneOptions& o) {
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_LE(std::abs(pts[i].x()), o.plot_size_x_m / 2);
    EXPECT_LE(std::abs(pts[i].y()), o.plot_size_y_m / 2);
    EXPECT_GE(NearestNeighbour(pts, i), o.min_spacing_m) << "stem " << i;
  }
}

TEST(PlacementTest, RandomHasTheDensityAndSpacingAndLooksRandom) {
  const config::SceneOptions o = Hectare("random");
  const auto pts = PlaceStems(o, KeepOutCorridor(), 0.0, 1);
  EXPECT_NEAR(static_cast<double>(pts.size()), 400.0, 400 * 0.15);
  ExpectInsideAndSpaced(pts, o);
  EXPECT_NEAR(ClarkEvans(pts, 1e4), 1.0, 0.12);
}

TEST(PlacementTest, RegularIsAJitteredGridAtTheDensitySpacing) {
  const config::SceneOptions o = Hectare("regular");
  const auto pts = PlaceStems(o, KeepOutCorridor(), 0.0, 2);
  EXPECT_NEAR(static_cast<double>(pts.size()), 400.0, 400 * 0.15);
  ExpectInsideAndSpaced(pts, o);
  // Spacing √(10⁴/400) = 5 m: every stem has a neighbour near 5 m.
  for (size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(NearestNeighbour(pts, i), 5.0, 2.0);
  EXPECT_GT(ClarkEvans(pts, 1e4), 1.6);
}

TEST(PlacementTest, ClusteredIsAggregated) {
  const config::SceneOptions o = Hectare("clustered");
  const auto pts = PlaceStems(o, KeepOutCorridor(), 0.0, 3);
  EXPECT_NEAR(static_cast<double>(pts.size()), 400.0, 400 * 0.15);
  ExpectInsideAndSpaced(pts, o);
  EXPECT_LT(ClarkEvans(pts, 1e4), 0.85);
}

TEST(PlacementTest, KeepOutCorridorIsRespectedForEveryProcess) {
  const std::vector<Eigen::Vector2d> path = {{-50, -40}, {0, 10}, {20, 10}, {45, 45}};
  const KeepOutCorridor corridor(path, 1.5);
  for (const std::string placement : {"random", "regular", "clustered"}) {
    const config::SceneOptions o = Hectare(placement);
    const auto pts = PlaceStems(o, corridor, 0.4, 4);
    EXPECT_GT(pts.size(), 300u) << placement;
    for (const Eigen::Vector2d& p : pts) {
      EXPECT_GE(corridor.DistanceToPath(p), 1.9) << placement << " at " << p.transpose();
    }
  }
  // Random placement refills displaced stems elsewhere: the density holds.
  EXPECT_EQ(PlaceStems(Hectare("random"), corridor, 0.4, 4).size(), 400u);
}

TEST(PlacementTest, SameSeedSameStemsOtherSeedOtherStems) {
  const config::SceneOptions o = Hectare("clustered");
  const auto a = PlaceStems(o, KeepOutCorridor(), 0.0, 10);
  const auto b = PlaceStems(o, KeepOutCorridor(), 0.0, 10);
  const auto c = PlaceStems(o, KeepOutCorridor(), 0.0, 11);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  EXPECT_NE(a.front(), c.front());
}

TEST(PlacementTest, ZeroDensityGivesNoStems) {
  config::SceneOptions o = Hectare("random");
  o.density_stems_per_ha = 0;
  EXPECT_TRUE(PlaceStems(o, KeepOutCorridor(), 0.0, 1).empty());
}

}  // namespace
}  // namespace forestinv::sim
