#include "forestinv/segment/bark_voxels.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace forestinv::segment {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

uint8_t Flags(const VoxelFeatures& f, const config::SegmentOptions& options) {
  const double grow_scatter = std::min(1.0 / 3, 2 * options.trunk_max_scatter);
  const bool seed = IsBarkLike(f, options.trunk_max_tilt_deg, options.trunk_max_scatter) ||
                    IsTubeLike(f, options.trunk_max_tilt_deg, options);
  const bool grow = IsBarkLike(f, options.trunk_grow_tilt_deg, grow_scatter) ||
                    IsTubeLike(f, options.trunk_grow_tilt_deg, options);
  return (seed ? kBarkSeed : 0) | (grow ? kBarkGrow : 0);
}

}  // namespace

bool IsBarkLike(const VoxelFeatures& f, double tilt_deg, double max_scatter) {
  if (!f.valid() || f.scatter > max_scatter) return false;
  if (f.linear()) return f.axis_z >= std::cos(tilt_deg * kDegToRad);
  return f.normal_z <= std::sin(tilt_deg * kDegToRad);
}

bool IsTubeLike(const VoxelFeatures& f, double tilt_deg, const config::SegmentOptions& options) {
  if (!f.valid() || options.trunk_tube_min_linearity <= 0 || f.linearity < options.trunk_tube_min_linearity) {
    return false;
  }
  if (f.axis_z < std::cos(tilt_deg * kDegToRad)) return false;
  // λ2 / λ1 and λ3 / λ1 from linearity = (λ1 − λ2) / λ1, planarity = (λ2 − λ3) / λ1.
  const double l2 = 1.0 - f.linearity, l3 = l2 - f.planarity;
  if (!(l2 > 0) || l3 < options.trunk_tube_min_roundness * l2) return false;
  // A tube of radius r: λ2 + λ3 = r² (r²/2 across each horizontal axis).
  const double radius = f.sigma_m * std::sqrt(std::max(0.0, l2 + l3));
  return radius <= options.trunk_tube_max_radius_m;
}

BarkVoxels FindBarkVoxels(const std::vector<Eigen::Vector3d>& points, const VoxelGrid& grid,
                          const std::vector<VoxelFeatures>& features, const config::SegmentOptions& options) {
  const size_t nv = grid.num_voxels();
  BarkVoxels out;
  out.flags.resize(nv);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) out.flags[v] = Flags(features[v], options);
  });
  if (options.fine_scale_min_points <= 0) return out;

  // The dense voxels not already seeds whose main axis is near vertical (a tube
  // of a stem is a little longer along the stem than across it), and their points.
  const double min_axis_z = std::cos(options.trunk_grow_tilt_deg * kDegToRad);
  std::vector<uint32_t> dense, subset_of;  // voxel numbers; input index of each subset point
  std::vector<uint32_t> first;             // first subset point of each dense voxel
  for (size_t v = 0; v < nv; ++v) {
    if ((out.flags[v] & kBarkSeed) || features[v].num_points < static_cast<uint32_t>(options.fine_scale_min_points) ||
        features[v].axis_z < min_axis_z) {
      continue;
    }
    dense.push_back(static_cast<uint32_t>(v));
    first.push_back(static_cast<uint32_t>(subset_of.size()));
    for (uint32_t k = grid.voxel_begin(v); k < grid.voxel_begin(v + 1); ++k) subset_of.push_back(grid.point_order()[k]);
  }
  out.fine_voxels = dense.size();
  if (dense.empty()) return out;
  // The fine grid holds only those points: a dense voxel's fine neighbourhood
  // stays within it and its neighbours when they are dense too, and is cut off
  // at sparse neighbours — which only loses some fine verdicts near its edge.
  std::vector<Eigen::Vector3d> subset(subset_of.size());
  for (size_t k = 0; k < subset.size(); ++k) subset[k] = points[subset_of[k]];
  const VoxelGrid fine(subset, grid.voxel_size_m() / 2);
  const std::vector<VoxelFeatures> fine_features =
      ComputeVoxelFeatures(fine, options.pca_radius_m / 2, options.pca_min_points);
  std::vector<uint8_t> fine_flags(fine.num_voxels());
  for (size_t u = 0; u < fine.num_voxels(); ++u) fine_flags[u] = Flags(fine_features[u], options);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, dense.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j != r.end(); ++j) {
      const uint32_t v = dense[j];
      const uint32_t n = grid.voxel_begin(v + 1) - grid.voxel_begin(v);
      uint32_t seed = 0, grow = 0;
      for (uint32_t e = 0, k = first[j]; e < n; ++e, ++k) {
        const uint8_t f = fine_flags[fine.voxel_of_point()[k]];
        seed += (f & kBarkSeed) ? 1 : 0;
        grow += (f & kBarkGrow) ? 1 : 0;
      }
      out.flags[v] |= (2 * seed > n ? kBarkSeed : 0) | (2 * grow > n ? kBarkGrow : 0);
    }
  });
  return out;
}

}  // namespace forestinv::segment
