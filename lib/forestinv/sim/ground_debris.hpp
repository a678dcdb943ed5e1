#pragma once
// Solid ground clutter: fallen logs and rocks, class other, tree_id −1,
// resting on (and partly sunk into) the terrain, clear of stems and of the
// platform corridor.
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/understory.hpp"

namespace forestinv::sim {

// Logs: 12-sided tubes 10–40 cm thick, 2–8 m long, following the terrain
// with their axis at 0.7 × radius above it, ends closed.
void AppendLogs(const UnderstoryContext& context, SceneGeometry* geometry);

// Rocks: 80-face irregular blobs 0.3–1.2 m across, flattened, with ~40 % of
// their height below ground.
void AppendRocks(const UnderstoryContext& context, SceneGeometry* geometry);

}  // namespace forestinv::sim
