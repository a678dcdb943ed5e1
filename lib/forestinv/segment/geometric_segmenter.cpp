#include "forestinv/segment/geometric_segmenter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <string>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/bark_voxels.hpp"
#include "forestinv/segment/debris.hpp"
#include "forestinv/segment/ground_filter.hpp"
#include "forestinv/segment/stem_tracking.hpp"
#include "forestinv/segment/trunk_voxels.hpp"
#include "forestinv/segment/voxel_features.hpp"
#include "forestinv/segment/voxel_grid.hpp"

namespace forestinv::segment {

namespace {

constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);
constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
constexpr uint8_t kFoliage = static_cast<uint8_t>(SemanticClass::kFoliage);
constexpr uint8_t kOther = static_cast<uint8_t>(SemanticClass::kOther);

// Seconds since `*since`, which moves on to now.
double Lap(std::chrono::steady_clock::time_point* since) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - *since).count();
  *since = now;
  return s;
}

}  // namespace

std::vector<uint8_t> SegmentGeometric(const PointCloud& map, const config::SegmentOptions& options,
                                      SegmentStats* stats, std::vector<float>* height_above_ground_m) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.Check(&why)) throw Error("segment." + why);
  const size_t n = map.size();
  std::vector<uint8_t> labels(n, kOther);
  SegmentStats local;
  local.points = n;
  if (n > 0) {
    auto lap = start;
    GroundFilterResult ground = FilterGround(map.xyz, options);
    local.ground_s = Lap(&lap);
    const std::vector<float>& h = ground.height_above_ground_m;
    local.ground_cells = ground.ground_cells;
    local.seed_cells = ground.seed_cells;

    const VoxelGrid grid(map.xyz, options.voxel_size_m);
    local.voxels_s = Lap(&lap);
    const std::vector<VoxelFeatures> features = ComputeVoxelFeatures(grid, options.pca_radius_m, options.pca_min_points);
    local.features_s = Lap(&lap);
    std::vector<float> voxel_h(grid.num_voxels());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.num_voxels(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t v = r.begin(); v != r.end(); ++v) {
        const Eigen::Vector3d m = grid.Mean(v);
        voxel_h[v] = static_cast<float>(m.z() - ground.surface.HeightAt(m.x(), m.y()));
      }
    });
    const BarkVoxels bark = FindBarkVoxels(map.xyz, grid, features, options);
    local.fine_voxels = bark.fine_voxels;
    const TrunkVoxels trunk = FindTrunkVoxels(grid, bark.flags, voxel_h, options);
    local.trunk_s = Lap(&lap);
    local.voxels = grid.num_voxels();
    local.trunk_seed_voxels = trunk.seed_voxels;
    local.trunk_pieces = trunk.pieces;
    local.trunk_pieces_kept = trunk.pieces_kept;
    local.trunk_grown_voxels = trunk.grown_voxels;

    const auto& voxel_of = grid.voxel_of_point();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        const double hi = h[i];
        const uint32_t v = voxel_of[i];
        if (!std::isfinite(hi) || hi < -options.ground_below_tolerance_m) {
          labels[i] = kOther;
        } else if (hi <= options.ground_max_height_m) {
          labels[i] = kGround;
        } else if (trunk.is_trunk[v]) {
          labels[i] = kTrunk;
        } else if (hi <= options.other_max_height_m && features[v].valid() &&
                   features[v].scatter <= options.other_max_scatter) {
          labels[i] = kOther;
        } else {
          labels[i] = kFoliage;
        }
      }
    });
    local.labels_s = Lap(&lap);
    if (options.stem_tracking) {
      const StemTrackingStats t = TrackStems(map.xyz, h, StemTrackingOptionsOf(options), &labels);
      local.tracked_stems = t.stems;
      local.tracked_points = t.points_relabelled;
      local.tracking_s = Lap(&lap);
    }
    if (options.debris) {
      DebrisOptions debris = DebrisOptionsOf(options);
      debris.other_elsewhere_is_foliage = true;
      const DebrisStats d = MarkDebris(map.xyz, h, debris, &labels);
      local.debris_pieces = d.pieces_kept;
      local.debris_points = d.points_relabelled;
      local.debris_s = Lap(&lap);
    }
    if (height_above_ground_m) *height_above_ground_m = std::move(ground.height_above_ground_m);
  } else if (height_above_ground_m) {
    height_above_ground_m->clear();
  }
  for (uint8_t l : labels) ++local.class_points[l];
  local.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = local;
  return labels;
}

}  // namespace forestinv::segment
