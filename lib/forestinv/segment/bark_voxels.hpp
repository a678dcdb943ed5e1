#pragma once
// Which voxels look like bark, from their local PCA: a thin surface whose
// normal is near horizontal (a patch of a stem seen from one side), or a line
// near vertical (a thin stem). Two strictnesses: the seed test of trunk pieces
// and the looser test trunk grows into (trunk_voxels.hpp).
//
// A stem thinner than the PCA ball fills it as a round tube along a near
// vertical axis; that is bark too (IsTubeLike).
//
// Dense maps (multi-scan TLS) see stems all round; a stem thinner than the PCA
// ball is then a tube inside it, neither a surface nor a line. Voxels with
// many points in their neighbourhood are therefore judged a second time at
// half the voxel size and radius, where the ball is a patch of the tube's
// wall again; a voxel is bark when most of its points are bark at either scale.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/segment/voxel_features.hpp"
#include "forestinv/segment/voxel_grid.hpp"

namespace forestinv::segment {

inline constexpr uint8_t kBarkSeed = 1;  // passes the seed test (trunk_max_tilt_deg, trunk_max_scatter)
inline constexpr uint8_t kBarkGrow = 2;  // passes the growing test (trunk_grow_tilt_deg, 2 × trunk_max_scatter)

// True when the features look like bark with the surface normal within tilt_deg
// of horizontal (for a line: the line within tilt_deg of vertical) and scatter
// at most max_scatter.
bool IsBarkLike(const VoxelFeatures& f, double tilt_deg, double max_scatter);

// True when the features look like a thin stem filling the PCA ball: a tube
// whose axis lies within tilt_deg of vertical (trunk_tube_* options).
bool IsTubeLike(const VoxelFeatures& f, double tilt_deg, const config::SegmentOptions& options);

struct BarkVoxels {
  std::vector<uint8_t> flags;  // per voxel of the grid: kBarkSeed | kBarkGrow
  size_t fine_voxels = 0;      // voxels judged again at the fine scale
};

// points: the grid's input points; features: ComputeVoxelFeatures of the grid.
BarkVoxels FindBarkVoxels(const std::vector<Eigen::Vector3d>& points, const VoxelGrid& grid,
                          const std::vector<VoxelFeatures>& features, const config::SegmentOptions& options);

}  // namespace forestinv::segment
