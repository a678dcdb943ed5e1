#include "forestinv/trees/stem_merge.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace forestinv::trees {
namespace {

// A line-like piece from z0 to z1 along `direction` through `at`.
AxisLine Piece(const Eigen::Vector3d& at, const Eigen::Vector3d& direction, double z0, double z1,
               bool line_like = true) {
  AxisLine a;
  a.centroid_m = at;
  a.direction = direction.normalized();
  a.line_like = line_like;
  a.min_z_m = z0;
  a.max_z_m = z1;
  a.num_points = 100;
  return a;
}

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

TEST(StemMergeTest, StackedCollinearPiecesAreOneStem) {
  const config::ClusterOptions o;
  const AxisLine low = Piece({0, 0, 0.75}, kUp, 0.5, 1.0);
  const AxisLine high = Piece({0.03, 0, 2.3}, kUp, 1.6, 3.0);
  EXPECT_TRUE(SameStem(low, high, o));
  EXPECT_TRUE(SameStem(high, low, o));
  // A leaning stem: the upper piece follows the lean.
  const Eigen::Vector3d lean(0.2, 0, 1);
  const AxisLine l1 = Piece(Eigen::Vector3d(0, 0, 0.75), lean, 0.5, 1.0);
  const AxisLine l2 = Piece(Eigen::Vector3d(0, 0, 0.75) + lean * 1.55, lean, 1.6, 3.0);
  EXPECT_TRUE(SameStem(l1, l2, o));
  // A short, thick lower piece (not line-like) under a leaning upper piece: its
  // assumed vertical axis misses the upper piece by 0.3 m, the upper axis hits it.
  const Eigen::Vector3d lean10(std::tan(10 * 3.14159265358979 / 180), 0, 1);
  const AxisLine stub = Piece(Eigen::Vector3d(0, 0, 0.75), kUp, 0.5, 1.0, false);
  const AxisLine upper = Piece(Eigen::Vector3d(0, 0, 0.75) + lean10 * 1.55, lean10, 1.6, 3.0);
  EXPECT_GT(stub.DistanceTo(upper.centroid_m), 0.25);
  EXPECT_TRUE(SameStem(stub, upper, o));
  EXPECT_TRUE(SameStem(upper, stub, o));
  // Two blobs: compared on vertical axes.
  EXPECT_TRUE(SameStem(stub, Piece({0.05, 0, 1.5}, kUp, 1.4, 1.6, false), o));
  EXPECT_FALSE(SameStem(stub, Piece({0.25, 0, 1.5}, kUp, 1.4, 1.6, false), o));
}

TEST(StemMergeTest, EachRuleRejects) {
  const config::ClusterOptions o;
  const AxisLine low = Piece({0, 0, 0.75}, kUp, 0.5, 1.0);
  // Gap too large.
  EXPECT_FALSE(SameStem(low, Piece({0, 0, 3.0}, kUp, 1.0 + o.merge_max_gap_m + 0.1, 3.5), o));
  // Side by side (overlapping heights), however close.
  EXPECT_FALSE(SameStem(low, Piece({0.05, 0, 0.8}, kUp, 0.6, 1.0), o));
  // Offset: a neighbouring stem's upper piece.
  EXPECT_FALSE(SameStem(low, Piece({0.3, 0, 2.3}, kUp, 1.6, 3.0), o));
  // Angle: a branch leaving at 40°.
  const Eigen::Vector3d branch(std::sin(0.7), 0, std::cos(0.7));
  EXPECT_FALSE(SameStem(low, Piece(Eigen::Vector3d(0, 0, 1.3) + branch * 0.3, branch, 1.2, 1.8), o));
  // ...but a blob (no direction of its own) in the same place is judged on offsets only.
  EXPECT_TRUE(SameStem(low, Piece({0.02, 0.02, 1.3}, kUp, 1.2, 1.4, false), o));
}

TEST(StemMergeTest, MergeIsTransitiveAndNumbersByFirstPiece) {
  const config::ClusterOptions o;
  const std::vector<AxisLine> pieces{
      Piece({5, 5, 0.75}, kUp, 0.5, 1.0),   // stem 0
      Piece({0, 0, 2.65}, kUp, 2.3, 3.0),   // stem 1 (top: too far above the bottom alone)
      Piece({0, 0, 0.75}, kUp, 0.5, 1.0),   // stem 1 (bottom)
      Piece({0, 0, 1.6}, kUp, 1.3, 1.8),    // stem 1 (middle: joins both)
      Piece({5, 5.5, 0.75}, kUp, 0.5, 1.0), // stem 2
  };
  EXPECT_EQ(MergeStemPieces(pieces, o), (std::vector<uint32_t>{0, 1, 1, 1, 2}));
  EXPECT_TRUE(MergeStemPieces({}, o).empty());
}


// Points of an arc of the circle (cx, cy, r) from a0 to a1 (deg), 0.5–2.5 m up,
// with ±3 mm of deterministic radial jitter.
void AddArc(double cx, double cy, double r, double a0, double a1, std::vector<Eigen::Vector3d>* xyz,
            std::vector<double>* height, std::vector<uint32_t>* piece) {
  int k = 0;
  for (double z = 0.5; z <= 2.5; z += 0.05) {
    for (double a = a0; a <= a1; a += 6, ++k) {
      const double rr = r + 0.003 * std::sin(12.9898 * k);
      const double t = a * 3.14159265358979 / 180;
      piece->push_back(static_cast<uint32_t>(xyz->size()));
      xyz->emplace_back(cx + rr * std::cos(t), cy + rr * std::sin(t), z + 100);
      height->push_back(z);
    }
  }
}

TEST(StemMergeTest, TwoSidesOfOneStemAreArcsOfOneStem) {
  const config::ClusterOptions o;
  std::vector<Eigen::Vector3d> xyz;
  std::vector<double> height;
  std::vector<uint32_t> west, east;
  AddArc(1, 2, 0.12, 120, 240, &xyz, &height, &west);  // seen from the west
  AddArc(1, 2, 0.12, -60, 60, &xyz, &height, &east);   // and from the east
  EXPECT_TRUE(ArcsOfOneStem(xyz, height, west, east, o));
  EXPECT_TRUE(ArcsOfOneStem(xyz, height, east, west, o));
}

TEST(StemMergeTest, TouchingStemsAndStackedPiecesAreNotArcsOfOneStem) {
  const config::ClusterOptions o;
  std::vector<Eigen::Vector3d> xyz;
  std::vector<double> height;
  std::vector<uint32_t> a, b, low, high;
  // Two stems 0.25 m apart, each seen from the south.
  AddArc(0, 0, 0.1, 200, 340, &xyz, &height, &a);
  AddArc(0.25, 0, 0.1, 200, 340, &xyz, &height, &b);
  EXPECT_FALSE(ArcsOfOneStem(xyz, height, a, b, o));
  // Pieces that do not share heights are SameStem's business, not this test's.
  AddArc(3, 0, 0.1, 0, 360, &xyz, &height, &low);
  for (uint32_t& i : low) {
    if (height[i] > 1.0) i = UINT32_MAX;
  }
  low.erase(std::remove(low.begin(), low.end(), UINT32_MAX), low.end());
  AddArc(3, 0, 0.1, 0, 360, &xyz, &height, &high);
  for (uint32_t& i : high) {
    if (height[i] < 1.5) i = UINT32_MAX;
  }
  high.erase(std::remove(high.begin(), high.end(), UINT32_MAX), high.end());
  EXPECT_FALSE(ArcsOfOneStem(xyz, height, low, high, o));
  EXPECT_FALSE(ArcsOfOneStem(xyz, height, a, {}, o));
}

}  // namespace
}  // namespace forestinv::trees
