#include "forestinv/dem/ground_tin.hpp"

#include <gtest/gtest.h>

#include <random>

namespace forestinv::dem {
namespace {

double Plane(double x, double y) { return 100.0 + 0.3 * x - 0.2 * y; }

std::vector<Eigen::Vector3d> PlanePoints(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  std::vector<Eigen::Vector3d> p;
  // The four corners make the hull the square [0, 10]².
  for (double x : {0.0, 10.0}) {
    for (double y : {0.0, 10.0}) p.emplace_back(x, y, Plane(x, y));
  }
  for (size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    p.emplace_back(x, y, Plane(x, y));
  }
  return p;
}

TEST(GroundTinTest, InterpolatesAPlaneExactlyInside) {
  const GroundTin tin(PlanePoints(500, 1));
  ASSERT_FALSE(tin.IsEmpty());
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  int32_t hint = 0;
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng), y = u(rng);
    const GroundTin::Probe p = tin.At(x, y, hint);
    hint = p.triangle;
    ASSERT_TRUE(p.inside);
    // Snapping the vertices by ≤ 0.05 mm moves the plane by less than 0.02 mm.
    EXPECT_NEAR(p.z_m, Plane(x, y), 2e-5);
  }
}

TEST(GroundTinTest, InterpolatesLinearlyBetweenTheVerticesOfOneTriangle) {
  const GroundTin tin({{0, 0, 0}, {2, 0, 2}, {0, 2, 4}});
  const GroundTin::Probe p = tin.At(0.5, 0.5, 0);
  ASSERT_TRUE(p.inside);
  EXPECT_NEAR(p.z_m, 0.5 * 1 + 0.5 * 2, 1e-4);
  // A vertex and an edge midpoint count as inside.
  EXPECT_TRUE(tin.At(2, 0, 0).inside);
  EXPECT_NEAR(tin.At(1, 1, 0).z_m, 3.0, 1e-4);
}

TEST(GroundTinTest, OutsideTheHullGivesTheNearestBoundaryPointAndItsHeight) {
  const GroundTin tin(PlanePoints(500, 3));
  struct Case {
    double x, y, nx, ny;
  };
  // East of the square, south of it, and beyond its north-west corner.
  for (const Case& c : {Case{12.0, 4.0, 10.0, 4.0}, Case{3.0, -0.5, 3.0, 0.0}, Case{-1.0, 11.0, 0.0, 10.0}}) {
    for (int32_t hint : {0, 100, 700}) {
      const GroundTin::Probe p = tin.At(c.x, c.y, hint);
      ASSERT_FALSE(p.inside);
      EXPECT_NEAR(p.nearest_xy.x(), c.nx, 1e-4);
      EXPECT_NEAR(p.nearest_xy.y(), c.ny, 1e-4);
      EXPECT_NEAR(p.hull_distance_m, std::hypot(c.x - c.nx, c.y - c.ny), 1e-4);
      EXPECT_NEAR(p.z_m, Plane(c.nx, c.ny), 1e-4);
    }
  }
}

}  // namespace
}  // namespace forestinv::dem
