#include "forestinv/dem/delaunay.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::dem {
namespace {

using Points = std::vector<Eigen::Vector2d>;

Points RandomPoints(size_t n, uint64_t seed, double size_m = 10.0, double x0 = 0, double y0 = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, size_m);
  Points p(n);
  for (auto& q : p) q = {x0 + u(rng), y0 + u(rng)};
  return p;
}

Points Grid(int nx, int ny, double step_m) {
  Points p;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) p.emplace_back(i * step_m, j * step_m);
  }
  return p;
}

// Convex hull vertex count and area by Andrew's monotone chain on the snapped
// grid points, keeping collinear boundary points (the triangulation uses them all).
struct Hull {
  size_t vertices = 0;
  double area_m2 = 0;
};
Hull ConvexHull(const Delaunay& d, size_t n) {
  std::vector<GridPoint> p;
  for (size_t i = 0; i < n; ++i) {
    if (d.IsVertex(static_cast<int32_t>(i))) p.push_back(d.Vertex(static_cast<int32_t>(i)));
  }
  std::sort(p.begin(), p.end(), [](const GridPoint& a, const GridPoint& b) {
    return a.x != b.x ? a.x < b.x : a.y < b.y;
  });
  std::vector<GridPoint> h;
  for (int pass = 0; pass < 2; ++pass) {
    const size_t base = h.size();
    for (const GridPoint& q : p) {
      while (h.size() >= base + 2 && Orient(h[h.size() - 2], h.back(), q) < 0) h.pop_back();
      h.push_back(q);
    }
    h.pop_back();
    std::reverse(p.begin(), p.end());
  }
  Hull out;
  out.vertices = h.size();
  double twice = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    const GridPoint& a = h[i];
    const GridPoint& b = h[(i + 1) % h.size()];
    twice += double(a.x) * double(b.y) - double(b.x) * double(a.y);
  }
  out.area_m2 = 0.5 * twice * d.frame().quantum_m() * d.frame().quantum_m();
  return out;
}

// Structure: adjacency is mutual across the same edge, finite triangles are
// counter-clockwise, ghosts form the hull, Euler's count holds and the
// triangles tile the hull.
void ExpectValid(const Delaunay& d, size_t n) {
  const auto& tris = d.triangles();
  double area = 0;
  size_t ghosts = 0;
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& tri = tris[t];
    for (int i = 0; i < 3; ++i) {
      const int32_t nb = tri.n[i];
      ASSERT_GE(nb, 0);
      ASSERT_LT(static_cast<size_t>(nb), tris.size());
      const int32_t a = tri.v[(i + 1) % 3], b = tri.v[(i + 2) % 3];
      int back = -1;
      for (int k = 0; k < 3; ++k) {
        if (tris[nb].n[k] == static_cast<int32_t>(t)) back = k;
      }
      ASSERT_GE(back, 0) << "triangle " << t << " edge " << i;
      // The neighbour holds the same edge, reversed.
      EXPECT_EQ(tris[nb].v[(back + 1) % 3], b);
      EXPECT_EQ(tris[nb].v[(back + 2) % 3], a);
    }
    if (d.IsGhost(static_cast<int32_t>(t))) {
      ++ghosts;
      continue;
    }
    const GridPoint &a = d.Vertex(tri.v[0]), &b = d.Vertex(tri.v[1]), &c = d.Vertex(tri.v[2]);
    ASSERT_EQ(Orient(a, b, c), 1) << "triangle " << t;
    area += 0.5 * (double(b.x - a.x) * double(c.y - a.y) - double(b.y - a.y) * double(c.x - a.x));
  }
  const Hull hull = ConvexHull(d, n);
  EXPECT_EQ(ghosts, hull.vertices);
  EXPECT_EQ(d.NumFiniteTriangles(), 2 * d.NumVertices() - hull.vertices - 2);
  const double q2 = d.frame().quantum_m() * d.frame().quantum_m();
  EXPECT_NEAR(area * q2, hull.area_m2, 1e-9 * hull.area_m2);
}

// The Delaunay property, by brute force: no vertex strictly inside any
// finite triangle's circumcircle.
void ExpectEmptyCircumcircles(const Delaunay& d, size_t n) {
  int violations = 0;
  for (size_t t = 0; t < d.triangles().size(); ++t) {
    if (d.IsGhost(static_cast<int32_t>(t))) continue;
    const auto& v = d.triangles()[t].v;
    for (size_t i = 0; i < n; ++i) {
      if (!d.IsVertex(static_cast<int32_t>(i))) continue;
      violations += InCircle(d.Vertex(v[0]), d.Vertex(v[1]), d.Vertex(v[2]), d.Vertex(static_cast<int32_t>(i))) > 0;
    }
  }
  EXPECT_EQ(violations, 0);
}

TEST(DelaunayTest, RandomPointsGiveAValidDelaunayTriangulation) {
  for (uint64_t seed : {1, 2, 3}) {
    const Points p = RandomPoints(400, seed);
    const Delaunay d(p);
    EXPECT_EQ(d.NumVertices(), p.size());
    EXPECT_EQ(d.duplicates_merged(), 0u);
    ExpectValid(d, p.size());
    ExpectEmptyCircumcircles(d, p.size());
  }
}

TEST(DelaunayTest, InsertionSeedDoesNotChangeTheTriangulationOfPointsInGeneralPosition) {
  const Points p = RandomPoints(500, 9);
  const auto edges = [](const Delaunay& d) {
    std::vector<std::pair<int32_t, int32_t>> e;
    for (const auto& t : d.triangles()) {
      for (int i = 0; i < 3; ++i) {
        const int32_t a = t.v[i], b = t.v[(i + 1) % 3];
        if (a != Delaunay::kInfinite && b != Delaunay::kInfinite) e.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
  };
  EXPECT_EQ(edges(Delaunay(p, 1)), edges(Delaunay(p, 12345)));
}

TEST(DelaunayTest, RegularGridWithCocircularSquaresIsValid) {
  // Every square's four corners are cocircular and every border row collinear.
  const Points p = Grid(15, 11, 0.5);
  const Delaunay d(p);
  EXPECT_EQ(d.NumVertices(), p.size());
  ExpectValid(d, p.size());
  ExpectEmptyCircumcircles(d, p.size());
  // All 15·11 points are vertices; the hull keeps its 2·(15+11)−4 border points.
  EXPECT_EQ(d.NumFiniteTriangles(), 2 * (14 * 10));
}

TEST(DelaunayTest, DuplicatesAreMergedWithoutChangingTheTriangulation) {
  Points p = Grid(8, 8, 1.0);
  const size_t unique = p.size();
  for (size_t i = 0; i < unique; ++i) {
    p.push_back(p[i]);
    p.push_back(p[i] + Eigen::Vector2d(2e-5, -2e-5));  // within half a 0.1 mm quantum
  }
  const Delaunay d(p);
  EXPECT_EQ(d.NumVertices(), unique);
  EXPECT_EQ(d.duplicates_merged(), 2 * unique);
  ExpectValid(d, p.size());
  ExpectEmptyCircumcircles(d, p.size());
}

TEST(DelaunayTest, TooFewOrCollinearPointsGiveAnEmptyTriangulation) {
  EXPECT_TRUE(Delaunay(Points{}).IsEmpty());
  EXPECT_TRUE(Delaunay(Points{{1, 1}}).IsEmpty());
  EXPECT_TRUE(Delaunay(Points{{1, 1}, {1, 1}, {1, 1}}).IsEmpty());
  EXPECT_TRUE(Delaunay(Points{{0, 0}, {1, 1}}).IsEmpty());
  Points line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.1 * i, 0.2 * i);
  EXPECT_TRUE(Delaunay(line).IsEmpty());
  // One point off the line: every line point becomes a vertex of a fan.
  line.emplace_back(1.0, 0.0);
  const Delaunay d(line);
  ASSERT_FALSE(d.IsEmpty());
  EXPECT_EQ(d.NumVertices(), line.size());
  EXPECT_EQ(d.NumFiniteTriangles(), line.size() - 2);
  ExpectValid(d, line.size());
  ExpectEmptyCircumcircles(d, line.size());
}

TEST(DelaunayTest, CollinearPointsOnTheHullAndCocircularRingsAreHandled) {
  Points p;
  // A ring of 64 points on one circle (all cocircular) plus its centre, and a
  // line of points along the bottom edge of its box.
  for (int k = 0; k < 64; ++k) {
    const double a = 2 * M_PI * k / 64;
    p.emplace_back(5 + 4 * std::cos(a), 5 + 4 * std::sin(a));
  }
  p.emplace_back(5, 5);
  for (int k = 0; k <= 20; ++k) p.emplace_back(0.5 * k, 0.0);
  const Delaunay d(p);
  ExpectValid(d, p.size());
  ExpectEmptyCircumcircles(d, p.size());
}

TEST(DelaunayTest, LocateFindsTheContainingTriangleOrTheHullEdgeFacingTheQuery) {
  const Points p = RandomPoints(2000, 4, 10.0, 600000.0, 6500000.0);  // UTM-sized coordinates
  const Delaunay d(p);
  ExpectValid(d, p.size());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 12.0);
  int32_t hint = 0;
  int inside = 0, outside = 0;
  for (int k = 0; k < 5000; ++k) {
    const GridPoint q = d.frame().ToGrid(600000.0 + u(rng), 6500000.0 + u(rng));
    hint = d.Locate(q, hint);
    const auto& v = d.triangles()[hint].v;
    if (d.IsGhost(hint)) {
      EXPECT_EQ(Orient(d.Vertex(v[0]), d.Vertex(v[1]), q), 1);
      ++outside;
    } else {
      for (int i = 0; i < 3; ++i) EXPECT_GE(Orient(d.Vertex(v[i]), d.Vertex(v[(i + 1) % 3]), q), 0);
      ++inside;
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
}

TEST(DelaunayTest, LargeInputStaysValid) {
  const Points p = RandomPoints(100000, 6, 100.0);
  const Delaunay d(p);
  EXPECT_EQ(d.NumVertices(), p.size());
  ExpectValid(d, p.size());
}

TEST(DelaunayTest, RejectsNonFiniteCoordinates) {
  EXPECT_THROW(Delaunay(Points{{0, 0}, {1, 0}, {0, NAN}}), Error);
}

}  // namespace
}  // namespace forestinv::dem
