#pragma once
// Stem tracking: follows each stem up from the band where it is found into
// the crown, where neither segmenter finds it. Above ~6 m a stem is among
// leaves and branches: the geometric segmenter's bark test is fooled by the
// clutter (and its band stops), and a range image shows a few pixels of bark
// between leaves. But the stem goes on as the same circle, a little narrower
// and a little shifted each half metre, and the points on that circle are
// its bark.
//
// Seeds: the trunk points between seed_min_height_m and seed_max_height_m
// above ground, joined into one seed per stem by 10 cm columns that touch;
// a seed's circle is the one most of its points lie on (three-point draws,
// then refitted), so a shrub's or a neighbour's points in its columns do not
// throw it off.
// From the top of a seed, slab after slab of slice_m: the circle predicted
// from the one below (centre moved along the stem's lean, same radius) is
// refined on the points near it (Gauss–Newton on the distances to the
// circle, with priors that keep centre and radius near the prediction), and
// accepted when enough points lie on it, spanning enough of its arc, and the
// inside of the circle is empty — a stem is solid: leaves inside a "circle"
// mean it is not one. The points within tolerance_m of an accepted circle
// become trunk. A slab without one is skipped (the prediction carried on);
// max_gap_slices such slabs in a row, or a radius below the trunk class's,
// end the stem. Then down from the seed to the ground in 10 cm slabs, each
// allowed to widen more (the root flare), while the bark stands clear of
// leaves: the stem's foot, which the segmenters call ground or leaves, is
// trunk down to 2 cm above the ground.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"

namespace forestinv::segment {

struct StemTrackingOptions {
  double seed_min_height_m = 1.0;  // trunk points in this band above ground seed the stems
  double seed_max_height_m = 3.0;
  double slice_m = 0.5;            // height of each tracked slab (m)
  double tolerance_m = 0.03;       // bark points lie within this of the circle (m)
  int max_gap_slices = 3;          // slabs in a row without a circle that end a stem
  double min_radius_m = 0.025;     // stems thinner than this are not trunk (the class's limit)
  int min_seed_points = 30;        // fewer seed points: no stem
};

// The stage's settings (segment.stem_tracking_*) with the rest at their defaults.
StemTrackingOptions StemTrackingOptionsOf(const config::SegmentOptions& options);

struct StemTrackingStats {
  size_t stems = 0;               // seeds tracked
  size_t slabs_accepted = 0;      // circles found above the seeds
  size_t points_relabelled = 0;   // points that became trunk
  double highest_circle_m = 0;    // height above ground of the highest circle accepted
};

// Relabels `labels` (SemanticClass values, one per point) in place: points on
// a tracked stem's circle become trunk (ground only at the stem's foot). `height_m` is
// each point's height above ground (NaN where unknown). Parallel over stems;
// the result does not depend on the thread count.
StemTrackingStats TrackStems(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_m,
                             const StemTrackingOptions& options, std::vector<uint8_t>* labels);

}  // namespace forestinv::segment
