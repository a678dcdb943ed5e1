#pragma once
// Logs and rocks on the ground ("other"), found on the map as solid bumps
// over a fine ground surface.
//
// The provisional ground (ground_filter.hpp) is fitted through half-metre
// cell minima and calls everything within ground_max_height_m of it ground:
// it has to, to absorb range noise, litter and micro-relief, and so it takes
// in every small log and the bottom of every rock. Here the ground points
// near that surface give a finer one (the median height of each 25 cm cell at
// the mean position of its points, a plane through the cells within a metre
// with the ones above it trimmed; cells under a rock or log, with no points
// near the ground, take the plane of those around them), and the map is cut
// into 10 cm columns. A column is raised when its lowest candidate point lies
// more than min_height_m (or, on rough ground, twice the roughness: the
// median minus the 16th percentile of the candidates' heights over the fine
// surface) above that surface: a rock or a log hides the ground under it,
// while a patch of grass or litter, or the ground itself, has points at the
// surface. Raised columns that touch make a piece (a column holding a single
// point links but does not count); a piece covering at least min_area_m2 is
// debris, and the candidate points of its columns and of the ring of columns
// around it (a rock's foot stands in columns with ground in them) higher than
// 1.5 cm (or one roughness) over the surface become other.
//
// Candidates are the points labelled ground or other up to max_height_m above
// the provisional ground; trunk and foliage are left alone. Measured on the
// fused maps of simulated surveys (truth maps, 2026-12-24), with the network's
// labels: "other" IoU 0.16 → 0.68 and mIoU 0.75 → 0.88 on the held-out survey
// (one small log), mIoU +0.04 to +0.08 on six others strewn with logs and
// rocks (models/README.md); with the geometric segmenter's, whose old
// smooth-patch "other" it overrules, held-out "other" 0.00 → 0.56.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"

namespace forestinv::segment {

struct DebrisOptions {
  double min_height_m = 0.03;  // a raised column's lowest point is this far above the fine surface
  double min_area_m2 = 0.02;   // smallest piece of raised columns that is debris
  double max_height_m = 1.0;   // candidates above the provisional ground by more are not looked at
  // Points labelled other outside every piece and its ring: those not raised
  // (min_height_m) become ground — a network's "other" on the bare ground
  // beside a log; with other_elsewhere_is_foliage the raised ones become
  // foliage — the geometric segmenter's smooth-patch rule, whose "other" the
  // pieces replace. The network's raised "other" is kept: the sides of big
  // rocks that no raised column covers.
  bool low_other_elsewhere_is_ground = true;
  bool other_elsewhere_is_foliage = false;
};

// The debris_* options of the segment section (max_height_m: other_max_height_m).
DebrisOptions DebrisOptionsOf(const config::SegmentOptions& options);

struct DebrisStats {
  size_t candidates = 0;         // points looked at
  double roughness_m = 0;        // the ground's: median minus 16th percentile of the candidates' rises
  size_t raised_columns = 0;     // 10 cm columns of two or more candidates, the lowest raised
  size_t pieces = 0;             // connected sets of raised columns
  size_t pieces_kept = 0;        // ...large enough to be debris
  size_t points_relabelled = 0;  // candidates made other (not counting those already other)
  size_t other_dropped = 0;      // points labelled other outside every piece, relabelled
  double elapsed_s = 0;
};

// Relabels candidate points of `labels` (SemanticClass values, one per point)
// as other where they belong to debris, and other ones elsewhere as the
// options say. height_above_ground_m is the
// provisional ground's height of each point (NaN where it has none; such
// points are not candidates). Throws Error when the sizes differ or an option
// is out of range (min_height_m ≤ 0, min_area_m2 < 0, max_height_m ≤ min_height_m).
DebrisStats MarkDebris(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_above_ground_m,
                       const DebrisOptions& options, std::vector<uint8_t>* labels);

}  // namespace forestinv::segment
