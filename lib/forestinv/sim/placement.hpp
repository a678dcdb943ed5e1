#pragma once
// Where the stems stand: a seeded point process inside the plot at the
// configured density, with a hard-core minimum spacing and a keep-out corridor
// around the platform path.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/keep_out.hpp"

namespace forestinv::sim {

// Stem ground positions (x, y in m) inside the plot [-size/2, size/2]², in the
// order they were drawn (callers sort them to assign ids).
//
// - random: sequential inhibition (a Poisson process with a hard core of
//   min_spacing_m), round(density · area) stems.
// - regular: a square plantation grid at the density's spacing with a seeded
//   offset and ~8 % jitter; nodes that fall in the corridor are left empty (a
//   track replaces a planting row), so the count can be a little lower.
// - clustered: a Thomas process (parents uniform, offspring Gaussian around
//   them, ~6 per cluster), hard-core as above, round(density · area) stems.
//
// For random and clustered, stems the corridor displaces are placed elsewhere,
// so the plot keeps its configured stems/ha. No stem is placed closer than
// `stem_clearance_m` (its own reach) plus the corridor radius to the path. If
// the plot cannot hold the requested count (corridor too wide, spacing too
// large) the process stops after a bounded number of attempts and returns
// fewer stems.
std::vector<Eigen::Vector2d> PlaceStems(const config::SceneOptions& options, const KeepOutCorridor& corridor,
                                        double stem_clearance_m, uint64_t seed);

}  // namespace forestinv::sim
