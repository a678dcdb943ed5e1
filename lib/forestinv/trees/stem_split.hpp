#pragma once
// Splitting a DBSCAN cluster that holds touching stems (trunks closer than ε,
// a multi-stemmed birch, a trunk leaning on another). A stem cut horizontally
// is a circle; k touching stems are k circles. Each horizontal slice of the
// cluster (every split_slice_step_m, split_slice_thickness_m thick) with at
// least split_min_slice_points is tested: it votes "k stems" for the smallest
// k in 2..split_max_stems such that one circle fits the slice badly (RMS >
// split_min_rms_m), k circles fit it well (RMS below split_max_rms_ratio of the
// one-circle RMS), every radius lies in [split_min_radius_m,
// split_max_radius_m], every circle holds ≥ 10 % of the slice, and no two
// circles overlap by more than a quarter of their radii (trunks do not
// interpenetrate). A partial arc of one stem never votes: one circle already
// fits it.
//
// A cluster splits when at least split_min_votes slices, and at least half of
// the tested ones, vote, and at least split_min_votes votes for the most voted k
// agree on where the stems are (each centre within its radius plus a 0.3 m/m
// lean of the best-covered voting slice's): a single slice can be fooled by a
// branch stub. Each stem's axis is then the least-squares line through its
// circle centres (vertical through the mean when all votes share a height),
// and every point goes to the stem whose rim (axis distance minus median
// radius) it is closest to. Each part is tested once more, for a stem the first
// test could not see.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/cluster_options.hpp"

namespace forestinv::trees {

struct StemSplit {
  // One entry per stem, each ascending; the input alone when it was not split.
  std::vector<std::vector<uint32_t>> parts;
  int tested_slices = 0;  // of the first (top-level) test
  int votes = 0;          // slices of the first test that voted "two stems"
};

// `indices` select one cluster from `xyz` (world, m) with `height_m` above
// ground per point (both indexed like the map).
StemSplit SplitTouchingStems(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
                             const std::vector<uint32_t>& indices, const config::ClusterOptions& options);

}  // namespace forestinv::trees
