#pragma once
// Local PCA per voxel: the covariance of the points in the ball of voxels
// around each voxel (exact sums of the voxels' moments, see voxel_grid.hpp),
// its eigenvalues λ1 ≥ λ2 ≥ λ3 and the shape figures the segmenter reads
// (Demantké et al. 2011, "Dimensionality based scale selection in 3D lidar
// point clouds": linearity, planarity, scatter; the normal is the λ3 axis).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/segment/voxel_grid.hpp"

namespace forestinv::segment {

struct VoxelFeatures {
  uint32_t num_points = 0;  // points in the neighbourhood; 0 when below the minimum (no features)
  float linearity = 0;      // (λ1 − λ2) / λ1
  float planarity = 0;      // (λ2 − λ3) / λ1
  float scatter = 0;        // λ3 / (λ1 + λ2 + λ3), 0 (a plane or line) to 1/3 (isotropic)
  float normal_z = 1;       // |z| of the λ3 axis: 0 for a vertical surface
  float axis_z = 0;         // |z| of the λ1 axis: 1 for a vertical line
  float sigma_m = 0;        // √λ1, the neighbourhood's extent along its main axis

  bool valid() const { return num_points > 0; }
  // Line-like (λ1 − λ2 above λ2 − λ3): the normal is then any direction across the line.
  bool linear() const { return linearity > planarity; }
};

// Features of every voxel of `grid` over the voxels whose centres lie within
// radius_m of its centre; voxels whose neighbourhood holds fewer than
// min_points points get none. Parallel over voxels; deterministic.
std::vector<VoxelFeatures> ComputeVoxelFeatures(const VoxelGrid& grid, double radius_m, int min_points);

}  // namespace forestinv::segment
