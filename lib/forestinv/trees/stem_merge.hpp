#pragma once
// Merging pieces of one stem that occlusion (a shrub, another stem, a gap in
// the scan pattern) broke along its axis. Two pieces are one stem when
//   - they are stacked: the vertical gap between them is at most merge_max_gap_m
//     and they overlap vertically by at most merge_max_overlap_m (side-by-side
//     pieces are two objects, however close);
//   - their axes agree: both elongated (AxisLine::line_like) pieces point within
//     merge_max_angle_deg of each other;
//   - they are collinear: the axis point of each piece (its section centre, or
//     its centroid when no circle fits; cluster_axis.hpp) lies within
//     merge_max_offset_m of the other piece's axis. A piece too short to be
//     line-like has no axis of its own: only its point is tested, against the
//     other's axis; two such pieces are tested on vertical axes, as stems are.
// Pieces are merged transitively (connected components over all pairs).
#include <cstdint>
#include <vector>

#include "forestinv/config/cluster_options.hpp"
#include "forestinv/trees/cluster_axis.hpp"

namespace forestinv::trees {

bool SameStem(const AxisLine& a, const AxisLine& b, const config::ClusterOptions& options);

// Per piece, the index of its stem: stems numbered 0, 1, ... in the order of
// their first piece. Independent of the thread count.
std::vector<uint32_t> MergeStemPieces(const std::vector<AxisLine>& pieces, const config::ClusterOptions& options);

}  // namespace forestinv::trees
