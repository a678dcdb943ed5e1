#pragma once
// The network's labels fused on a map, checked against the map's geometry.
// A range image is good at telling bark from leaves where a scan sees a stem
// well, and the geometric segmenter at finding the long vertical columns a
// stem makes in the map; where only one of them calls a point trunk it is
// about as often foliage or ground as trunk (held-out simulated survey,
// 2026-12-24: of the points only the network called trunk 28 % were trunk,
// of those only the geometric segmenter did 65 %), where both do 99.8 % are.
// So with network_trunk_confirm a fused trunk point stays trunk only where
// the geometric segmenter (run on the same map) agrees, else it takes the
// geometric segmenter's class; then, with stem_tracking, the stems are
// followed up into the crown (stem_tracking.hpp), where neither finds them;
// and with debris, logs and rocks the network called ground are found as
// solid bumps over the ground (debris.hpp).
#include <cstdint>
#include <vector>

#include "forestinv/config/segment_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/segment/debris.hpp"
#include "forestinv/segment/stem_tracking.hpp"

namespace forestinv::segment {

struct NetworkRefinementStats {
  size_t trunk_not_confirmed = 0;  // fused trunk points the geometric segmenter did not call trunk
  StemTrackingStats tracking;
  DebrisStats debris;
  double elapsed_s = 0;
};

// Refines `labels` (one SemanticClass value per point of `map`) in place.
// Does nothing when network_trunk_confirm, stem_tracking and debris are all off.
// Throws Error when the options fail Check() or the sizes differ.
NetworkRefinementStats RefineWithGeometry(const PointCloud& map, const config::SegmentOptions& options,
                                          std::vector<uint8_t>* labels);

}  // namespace forestinv::segment
