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
//
// Pieces side by side are one stem too when they are arcs of one circle: a stem
// seen from two sides with its middle hidden (ArcsOfOneStem).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/cluster_options.hpp"
#include "forestinv/trees/cluster_axis.hpp"

namespace forestinv::trees {

bool SameStem(const AxisLine& a, const AxisLine& b, const config::ClusterOptions& options);

// Per piece, the index of its stem: stems numbered 0, 1, ... in the order of
// their first piece. Independent of the thread count.
std::vector<uint32_t> MergeStemPieces(const std::vector<AxisLine>& pieces, const config::ClusterOptions& options);

// Whether pieces a and b (indices into xyz, with height_m above ground per
// point) are arcs of one stem: over the heights both cover (at most 0.5 m of
// them, around their middle; at least 0.2 m and 10 points of each), one circle
// (Taubin) fits the union of their points with RMS at most split_min_rms_m and
// a radius in [split_min_radius_m, split_max_radius_m]. Touching stems fit one
// circle worse than that: it is the test that split them.
bool ArcsOfOneStem(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
                   const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                   const config::ClusterOptions& options);

}  // namespace forestinv::trees
