#include "forestinv/segment/network_refinement.hpp"

#include <chrono>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"
#include "forestinv/segment/ground_filter.hpp"

namespace forestinv::segment {

NetworkRefinementStats RefineWithGeometry(const PointCloud& map, const config::SegmentOptions& options,
                                          std::vector<uint8_t>* labels) {
  const auto start = std::chrono::steady_clock::now();
  if (labels->size() != map.size()) throw Error("segment: the map and its labels differ in number");
  NetworkRefinementStats stats;
  if ((!options.network_trunk_confirm && !options.stem_tracking && !options.debris) || map.empty()) return stats;
  std::vector<float> height_m;
  if (options.network_trunk_confirm) {
    // The geometric segmenter's own trunk, before any tracking: the check is
    // of the network's stems against the columns the map shows.
    config::SegmentOptions untracked = options;
    untracked.stem_tracking = false;
    untracked.debris = false;
    const std::vector<uint8_t> geometric = SegmentGeometric(map, untracked, nullptr, &height_m);
    constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
    for (size_t i = 0; i < map.size(); ++i) {
      if ((*labels)[i] == kTrunk && geometric[i] != kTrunk) {
        (*labels)[i] = geometric[i];
        ++stats.trunk_not_confirmed;
      }
    }
  } else {
    std::string why;
    if (!options.Check(&why)) throw Error("segment." + why);
    height_m = FilterGround(map.xyz, options).height_above_ground_m;
  }
  if (options.stem_tracking) stats.tracking = TrackStems(map.xyz, height_m, StemTrackingOptionsOf(options), labels);
  if (options.debris) stats.debris = MarkDebris(map.xyz, height_m, DebrisOptionsOf(options), labels);
  stats.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace forestinv::segment
