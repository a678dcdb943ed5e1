#include "forestinv/segment/trunk_voxels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;

// On flat ground (height = z): a one-sided stem from 0.2 to 4 m and, 2 m away,
// a 0.5 m tall vertical patch; both bark-like, only the stem spans enough height.
struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<bool> stem;
};
Scene MakeScene() {
  Scene s;
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 6000; ++i) {
    const double a = kPi * u(rng);
    s.points.emplace_back(0.2 * std::cos(a), 0.2 * std::sin(a), 0.2 + 3.8 * u(rng));
    s.stem.push_back(true);
  }
  for (int i = 0; i < 1000; ++i) {
    s.points.emplace_back(2 + 0.4 * u(rng), 0, 1.5 + 0.5 * u(rng));
    s.stem.push_back(false);
  }
  return s;
}

TEST(TrunkVoxelsTest, KeepsTallColumnsAndGrowsDownToTheGround) {
  const Scene s = MakeScene();
  const config::SegmentOptions o;
  const VoxelGrid grid(s.points, o.voxel_size_m);
  const auto features = ComputeVoxelFeatures(grid, o.pca_radius_m, o.pca_min_points);
  std::vector<float> h(grid.num_voxels());
  for (size_t v = 0; v < h.size(); ++v) h[v] = static_cast<float>(grid.Mean(v).z());
  const auto bark = FindBarkVoxels(s.points, grid, features, o);
  const TrunkVoxels t = FindTrunkVoxels(grid, bark.flags, h, o);
  EXPECT_EQ(t.pieces_kept, 1u);
  EXPECT_GE(t.pieces, 2u);
  int stem = 0, stem_trunk = 0, low = 0, low_trunk = 0, patch_trunk = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const bool trunk = t.is_trunk[grid.voxel_of_point()[i]] != 0;
    if (!s.stem[i]) {
      patch_trunk += trunk;
    } else if (s.points[i].z() < o.trunk_min_height_m - 0.05) {
      ++low;  // below the seed band: reached by growing only
      low_trunk += trunk;
    } else {
      ++stem;
      stem_trunk += trunk;
    }
  }
  EXPECT_EQ(patch_trunk, 0);
  EXPECT_GE(stem_trunk, 0.95 * stem);
  // Observed 49 of 75: the lowest voxels are the stem's cut end, where the PCA
  // ball is half empty and less bark-like; without growing it is none (below).
  EXPECT_GE(low_trunk, 0.55 * low);
  EXPECT_GT(t.grown_voxels, 0u);

  // Without growing, the base below the band stays out.
  config::SegmentOptions no_grow = o;
  no_grow.trunk_grow_steps = 0;
  const TrunkVoxels t0 = FindTrunkVoxels(grid, bark.flags, h, no_grow);
  int low_trunk0 = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (s.stem[i] && s.points[i].z() < o.trunk_min_height_m - 0.1) low_trunk0 += t0.is_trunk[grid.voxel_of_point()[i]];
  }
  EXPECT_EQ(low_trunk0, 0);
  EXPECT_EQ(t0.grown_voxels, 0u);
}

}  // namespace
}  // namespace forestinv::segment
