#include "forestinv/segment/voxel_features.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace forestinv::segment {

std::vector<VoxelFeatures> ComputeVoxelFeatures(const VoxelGrid& grid, double radius_m, int min_points) {
  std::vector<VoxelFeatures> out(grid.num_voxels());
  const double size = grid.voxel_size_m();
  const int reach = std::max(1, static_cast<int>(std::floor(radius_m / size + 1e-9)));
  const double ratio = radius_m / size;
  const int reach_sq = static_cast<int>(std::floor(ratio * ratio + 1e-9));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.num_voxels(), 512), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3i cell = grid.Cell(v);
      // Moments about v's centre: a neighbour's moments about its own centre,
      // shifted by d = (its cell − v's cell) · size.
      double n = 0;
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
      grid.ForEachNeighbour(v, reach, reach_sq, [&](size_t u) {
        const VoxelMoments& m = grid.moments(u);
        const Eigen::Vector3d d = (grid.Cell(u) - cell).cast<double>() * size;
        const Eigen::Matrix3d sd = m.sum * d.transpose();
        n += m.count;
        s += m.sum + m.count * d;
        ss += m.sum_sq + sd + sd.transpose() + m.count * d * d.transpose();
      });
      if (n < min_points) continue;
      const Eigen::Vector3d mean = s / n;
      const Eigen::Matrix3d cov = ss / n - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      // Ascending: λ3 = values[0] ≤ λ2 ≤ λ1 = values[2].
      const Eigen::Vector3d values = eig.eigenvalues().cwiseMax(0.0);
      const double l1 = values[2], l2 = values[1], l3 = values[0];
      VoxelFeatures& f = out[v];
      if (!(l1 > 0)) continue;  // all points at one spot
      f.num_points = static_cast<uint32_t>(n);
      f.linearity = static_cast<float>((l1 - l2) / l1);
      f.planarity = static_cast<float>((l2 - l3) / l1);
      f.scatter = static_cast<float>(l3 / (l1 + l2 + l3));
      f.normal_z = static_cast<float>(std::abs(eig.eigenvectors()(2, 0)));
      f.axis_z = static_cast<float>(std::abs(eig.eigenvectors()(2, 2)));
      f.sigma_m = static_cast<float>(std::sqrt(l1));
    }
  });
  return out;
}

}  // namespace forestinv::segment
