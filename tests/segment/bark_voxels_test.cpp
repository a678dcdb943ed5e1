#include "forestinv/segment/bark_voxels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A densely scanned stem seen all round (TLS): radius 0.1 m, inside the 0.2 m
// PCA ball a tube, neither surface nor line.
std::vector<Eigen::Vector3d> Tube(double radius_m, int n) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * u(rng);
    p.emplace_back(radius_m * std::cos(a), radius_m * std::sin(a), 2 * u(rng));
  }
  return p;
}

double SeedShare(const std::vector<Eigen::Vector3d>& points, const config::SegmentOptions& o) {
  const VoxelGrid grid(points, o.voxel_size_m);
  const auto features = ComputeVoxelFeatures(grid, o.pca_radius_m, o.pca_min_points);
  const BarkVoxels bark = FindBarkVoxels(points, grid, features, o);
  size_t seeds = 0;
  for (size_t i = 0; i < points.size(); ++i) seeds += (bark.flags[grid.voxel_of_point()[i]] & kBarkSeed) ? 1 : 0;
  return static_cast<double>(seeds) / points.size();
}

TEST(BarkVoxelsTest, DenseTubesAreBarkAtTheFineScale) {
  const auto tube = Tube(0.1, 60000);
  config::SegmentOptions o;
  o.trunk_tube_min_linearity = 0;  // the fine scale alone
  const double with_fine = SeedShare(tube, o);
  o.fine_scale_min_points = 0;
  const double coarse_only = SeedShare(tube, o);
  std::printf("bark seed share of a dense 0.1 m tube: %.3f with the fine scale, %.3f without\n", with_fine,
              coarse_only);
  // Observed 0.72 and ~0: the fine ball is a patch of wall again, except where
  // it reaches across the tube (its ends, sparse spots).
  EXPECT_GT(with_fine, 0.65);
  EXPECT_LT(coarse_only, 0.1);  // the reason for the fine scale
}

// A sparse real stem (TreeLS pine plot: ~150 points per 0.5 m of a 16 cm stem)
// fills the 0.2 m ball as a round tube: the tube rule makes it bark; a foliage
// clump (points throughout a volume) and a horizontal branch stay out.
TEST(BarkVoxelsTest, SparseThinStemIsBarkByTheTubeRule) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  const auto stem = Tube(0.08, 600);
  std::vector<Eigen::Vector3d> clump, branch;
  for (int i = 0; i < 600; ++i) {
    clump.emplace_back(0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng));
    const double a = 2 * kPi * u(rng);
    branch.emplace_back(2 * u(rng), 0.05 * std::cos(a), 1 + 0.05 * std::sin(a));
  }
  config::SegmentOptions o;
  const double with_rule = SeedShare(stem, o);
  EXPECT_LT(SeedShare(clump, o), 0.05);
  EXPECT_LT(SeedShare(branch, o), 0.05);
  o.trunk_tube_min_linearity = 0;
  const double without = SeedShare(stem, o);
  std::printf("bark seed share of a sparse 8 cm tube: %.3f with the tube rule, %.3f without\n", with_rule, without);
  EXPECT_GT(with_rule, 0.6);
  EXPECT_LT(without, 0.2);
}

TEST(BarkVoxelsTest, OneSidedStemIsBarkAndTiltedPlaneIsNot) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> arc, tilted;
  for (int i = 0; i < 8000; ++i) {
    const double a = kPi * u(rng);
    arc.emplace_back(0.25 * std::cos(a), 0.25 * std::sin(a), 2 * u(rng));
    // A plane tilted 45° (a leaning slab, a rock face): not a stem.
    const double s = u(rng), t = u(rng);
    tilted.emplace_back(s, t, t);
  }
  const config::SegmentOptions o;
  EXPECT_GT(SeedShare(arc, o), 0.9);
  EXPECT_LT(SeedShare(tilted, o), 0.05);
  VoxelFeatures f;
  EXPECT_FALSE(IsBarkLike(f, 20, 0.06));  // no features
}

}  // namespace
}  // namespace forestinv::segment
