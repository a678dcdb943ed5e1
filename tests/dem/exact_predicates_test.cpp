#include "forestinv/dem/exact_predicates.hpp"

#include <gtest/gtest.h>

#include <random>

namespace forestinv::dem {
namespace {

constexpr int64_t kBig = int64_t{1} << 26;  // inside the exact range of InCircle

TEST(ExactPredicatesTest, OrientSigns) {
  EXPECT_EQ(Orient({0, 0}, {1, 0}, {0, 1}), 1);
  EXPECT_EQ(Orient({0, 0}, {0, 1}, {1, 0}), -1);
  EXPECT_EQ(Orient({0, 0}, {1, 1}, {2, 2}), 0);
  // Near the limit of the query range the products reach ~2^62 and stay exact:
  // a one-unit step off a long diagonal is still seen.
  const int64_t far = GridFrame::kMaxQuerySpan;
  EXPECT_EQ(Orient({-far, -far}, {far, far}, {far - 1, far - 1}), 0);
  EXPECT_EQ(Orient({-far, -far}, {far, far}, {far - 1, far}), 1);
  EXPECT_EQ(Orient({-far, -far}, {far, far}, {far, far - 1}), -1);
}

TEST(ExactPredicatesTest, InCircleIsExactOnAndNextToALargeCircle) {
  // The circle through (0,0), (2^26,0), (0,2^26) passes through (2^26,2^26).
  const GridPoint a{0, 0}, b{kBig, 0}, c{0, kBig};
  EXPECT_EQ(InCircle(a, b, c, {kBig, kBig}), 0);
  // One quantum inside or outside, where a double evaluation has lost the sign.
  EXPECT_EQ(InCircle(a, b, c, {kBig - 1, kBig}), 1);
  EXPECT_EQ(InCircle(a, b, c, {kBig, kBig + 1}), -1);
  EXPECT_EQ(InCircle(a, b, c, {kBig / 2, kBig / 2}), 1);
  EXPECT_EQ(InCircle(a, b, c, {-1, -1}), -1);
  // The vertices themselves lie on the circle.
  EXPECT_EQ(InCircle(a, b, c, a), 0);
  EXPECT_EQ(InCircle(a, b, c, c), 0);
}

TEST(ExactPredicatesTest, InCircleOnRegularGridIsZeroForEverySquare) {
  // Every unit square's corners are cocircular: the degenerate case of a grid.
  for (int64_t x = 0; x < 5; ++x) {
    for (int64_t y = 0; y < 5; ++y) {
      const int64_t s = 1000 + 37 * x;  // side length
      const GridPoint p{x * 1000003, y * 999983};
      EXPECT_EQ(InCircle(p, {p.x + s, p.y}, {p.x + s, p.y + s}, {p.x, p.y + s}), 0);
    }
  }
}

TEST(ExactPredicatesTest, InCircleSignSurvivesScalingAndTranslationOfDegenerateInputs) {
  // Points on a small integer lattice are often cocircular or collinear, and
  // there a plain long double determinant is exact. Scaling by 2^20 and
  // translating keeps the sign (det scales by s^4) but makes products far too
  // large for doubles, so the filter must hand these to the exact path.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int64_t> coord(-20, 20);
  const int64_t scale = int64_t{1} << 20, shift_x = 12345678, shift_y = 23456789;
  int zeros = 0, decided = 0;
  for (int i = 0; i < 20000; ++i) {
    GridPoint p[4];
    for (GridPoint& q : p) q = {coord(rng), coord(rng)};
    if (Orient(p[0], p[1], p[2]) <= 0) continue;
    long double m[3][3];
    for (int k = 0; k < 3; ++k) {
      const long double dx = p[k].x - p[3].x, dy = p[k].y - p[3].y;
      m[k][0] = dx, m[k][1] = dy, m[k][2] = dx * dx + dy * dy;
    }
    const long double det = m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) -
                            m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2]) +
                            m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
    const int expected = (det > 0) - (det < 0);
    EXPECT_EQ(InCircle(p[0], p[1], p[2], p[3]), expected);
    GridPoint big[4];
    for (int k = 0; k < 4; ++k) big[k] = {p[k].x * scale + shift_x, p[k].y * scale + shift_y};
    EXPECT_EQ(InCircle(big[0], big[1], big[2], big[3]), expected);
    EXPECT_EQ(Orient(big[0], big[1], big[3]), Orient(p[0], p[1], p[3]));
    zeros += expected == 0;
    ++decided;
  }
  EXPECT_GT(decided, 5000);
  EXPECT_GT(zeros, 20);  // the degenerate case was exercised
}

TEST(ExactPredicatesTest, StrictlyBetween) {
  EXPECT_TRUE(StrictlyBetween({0, 0}, {4, 4}, {2, 2}));
  EXPECT_FALSE(StrictlyBetween({0, 0}, {4, 4}, {4, 4}));
  EXPECT_FALSE(StrictlyBetween({0, 0}, {4, 4}, {0, 0}));
  EXPECT_FALSE(StrictlyBetween({0, 0}, {4, 4}, {5, 5}));
  EXPECT_FALSE(StrictlyBetween({0, 0}, {4, 4}, {-1, -1}));
}

TEST(ExactPredicatesTest, GridFrameSnapsToTenthOfAMillimetre) {
  const GridFrame frame(600000.0, 6500000.0, 600100.0, 6500100.0);
  EXPECT_DOUBLE_EQ(frame.quantum_m(), 1e-4);
  const GridPoint g = frame.ToGrid(600012.34567, 6500050.00004);
  EXPECT_EQ(g.x, 123457);
  EXPECT_EQ(g.y, 500000);
  EXPECT_NEAR(frame.ToX(g.x), 600012.3457, 1e-6);
  EXPECT_NEAR(frame.ToY(g.y), 6500050.0, 1e-6);
}

TEST(ExactPredicatesTest, GridFrameKeepsWideBoxesInsideTheExactRange) {
  const GridFrame frame(0, 0, 50000.0, 10.0);  // 50 km: wider than 2^27 quanta
  EXPECT_GT(frame.quantum_m(), 1e-4);
  EXPECT_LE(frame.ToGrid(50000.0, 10.0).x, GridFrame::kMaxInsertSpan);
  EXPECT_GE(frame.ToGrid(0.0, 0.0).x, 0);
  // Far queries are clamped, not wrapped.
  EXPECT_EQ(frame.ToGrid(1e12, -1e12).x, GridFrame::kMaxQuerySpan);
  EXPECT_EQ(frame.ToGrid(1e12, -1e12).y, -GridFrame::kMaxQuerySpan);
}

}  // namespace
}  // namespace forestinv::dem
