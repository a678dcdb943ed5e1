// Convex hull, shoelace area and point-in-polygon on hand-drawn polygons;
// the DEM's coverage and the choice between boundary and hull.
#include "forestinv/report/plot_area.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::report {
namespace {

using V = Eigen::Vector2d;

// An L: the 4 × 1 foot and the 1 × 2 upright above its left end; area 4 + 2 = 6 m².
std::vector<V> LShape() { return {V(0, 0), V(4, 0), V(4, 1), V(1, 1), V(1, 3), V(0, 3)}; }

TEST(PlotAreaTest, ShoelaceOfKnownPolygons) {
  EXPECT_DOUBLE_EQ(PolygonAreaM2(LShape()), 6.0);
  const std::vector<V> l = LShape();
  const std::vector<V> clockwise(l.rbegin(), l.rend());
  EXPECT_DOUBLE_EQ(PolygonAreaM2(clockwise), 6.0);
  // A triangle with base 10 and height 3.
  EXPECT_DOUBLE_EQ(PolygonAreaM2({V(100, 200), V(110, 200), V(103, 203)}), 15.0);
  EXPECT_EQ(PolygonAreaM2({V(0, 0), V(1, 1)}), 0.0);
}

TEST(PlotAreaTest, ConvexHullOfTheL) {
  // The hull cuts the inner corner (1, 1): the L plus the triangle
  // (1, 1), (4, 1), (1, 3) of area 3·2/2 = 3, so 9 m².
  std::vector<V> points = LShape();
  points.push_back(V(0.5, 0.5));  // inside
  points.push_back(V(2, 0));      // on the edge: collinear, dropped
  points.push_back(V(4, 0));      // repeated
  const std::vector<V> hull = ConvexHull(points);
  const std::vector<V> expected{V(0, 0), V(4, 0), V(4, 1), V(1, 3), V(0, 3)};  // counter-clockwise
  ASSERT_EQ(hull.size(), expected.size());
  for (size_t i = 0; i < hull.size(); ++i) {
    EXPECT_EQ(hull[i], expected[i]) << i;
  }
  EXPECT_DOUBLE_EQ(PolygonAreaM2(hull), 9.0);
}

TEST(PlotAreaTest, DegenerateHulls) {
  EXPECT_TRUE(ConvexHull({}).empty());
  EXPECT_EQ(ConvexHull({V(1, 1), V(1, 1)}).size(), 1u);
  // Collinear points: the two ends, no area.
  const auto line = ConvexHull({V(0, 0), V(1, 1), V(2, 2), V(3, 3)});
  ASSERT_EQ(line.size(), 2u);
  EXPECT_EQ(PolygonAreaM2(line), 0.0);
  // Points that are not finite are ignored.
  EXPECT_EQ(ConvexHull({V(0, 0), V(1, 0), V(0, 1), V(NAN, 5)}).size(), 3u);
}

TEST(PlotAreaTest, InsideTheL) {
  const auto l = LShape();
  EXPECT_TRUE(InsidePolygon(l, V(0.5, 2)));
  EXPECT_TRUE(InsidePolygon(l, V(3, 0.5)));
  EXPECT_FALSE(InsidePolygon(l, V(2, 2)));  // in the hull, not in the L
  EXPECT_FALSE(InsidePolygon(l, V(-1, 0.5)));
  EXPECT_TRUE(InsidePolygon(l, V(2, 0)));  // on an edge
  EXPECT_TRUE(InsidePolygon(l, V(4, 1)));  // a vertex
  EXPECT_TRUE(InsidePolygon(l, V(1, 2)));  // the inner edge
  EXPECT_FALSE(InsidePolygon(l, V(NAN, 1)));
}

TEST(PlotAreaTest, CoverageOfADem) {
  // 3 × 2 cells of 2 m, north-west corner (10, 20); the south-east cell is
  // nodata. Valid: x ∈ [10, 16] × y ∈ [18, 20] and x ∈ [10, 14] × y ∈ [16, 18].
  // The hull cuts the missing cell's corner diagonally: 6·4 − 2·2/2 = 22 m².
  Raster dem(3, 2, 10, 20, 2, 5.0f);
  dem.At(1, 2) = dem.nodata;
  const std::vector<V> hull = ConvexHull(CoverageCorners(dem));
  EXPECT_DOUBLE_EQ(PolygonAreaM2(hull), 22.0);
  EXPECT_EQ(hull.size(), 5u);
  EXPECT_TRUE(CoverageCorners(Raster(2, 2, 0, 0, 1, NAN)).empty());
}

TEST(PlotAreaTest, BoundaryOrHull) {
  // A clockwise square boundary 30 × 20 m, turned counter-clockwise.
  const PlotArea b = ResolvePlotArea({0, 0, 0, 20, 30, 20, 30, 0}, {V(0, 0), V(1, 0), V(0, 1)});
  EXPECT_EQ(b.source, "boundary");
  EXPECT_DOUBLE_EQ(b.area_m2, 600.0);
  ASSERT_EQ(b.polygon_m.size(), 4u);
  EXPECT_GT((b.polygon_m[1] - b.polygon_m[0]).x() * (b.polygon_m[2] - b.polygon_m[1]).y() -
                (b.polygon_m[1] - b.polygon_m[0]).y() * (b.polygon_m[2] - b.polygon_m[1]).x(),
            0);
  const PlotArea h = ResolvePlotArea({}, LShape());
  EXPECT_EQ(h.source, "convex_hull");
  EXPECT_DOUBLE_EQ(h.area_m2, 9.0);
  const PlotArea none = ResolvePlotArea({}, {});
  EXPECT_EQ(none.source, "none");
  EXPECT_EQ(none.area_m2, 0.0);
  EXPECT_THROW(ResolvePlotArea({0, 0, 1, 1, 2}, {}), Error);
  EXPECT_THROW(ResolvePlotArea({0, 0, 1, 1}, {}), Error);
}

}  // namespace
}  // namespace forestinv::report
