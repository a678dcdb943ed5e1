#pragma once
// Which voxels are trunk: seeds are bark-like voxels — a thin, vertical
// surface or a vertical line in the local PCA — in the height band above the
// ground. Seeds that touch form pieces; a piece is kept only when it spans
// enough height (a stem section between branches is a tall column, leaves that
// happen to look vertical are isolated specks). Kept pieces then grow a few
// voxels into looser bark-like neighbours, the bark around knots, collars and
// the root flare.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/segment/bark_voxels.hpp"
#include "forestinv/segment/voxel_grid.hpp"

namespace forestinv::segment {

struct TrunkVoxels {
  std::vector<uint8_t> is_trunk;  // per voxel
  size_t seed_voxels = 0;         // bark-like voxels in the band
  size_t pieces = 0;              // connected sets of seeds
  size_t pieces_kept = 0;         // ... spanning trunk_min_span_m with trunk_min_points
  size_t grown_voxels = 0;        // voxels added by growing
};

// bark: per voxel, kBarkSeed | kBarkGrow flags (bark_voxels.hpp);
// voxel_height_m: each voxel's height above ground (NaN when unknown).
TrunkVoxels FindTrunkVoxels(const VoxelGrid& grid, const std::vector<uint8_t>& bark,
                            const std::vector<float>& voxel_height_m, const config::SegmentOptions& options);

}  // namespace forestinv::segment
