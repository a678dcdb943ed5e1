#pragma once
// The woody parts of a tree besides the main stem: the two leaders of a forked
// stem and the few big branches leaving the stem at the crown base.
#include <cstdint>

#include "forestinv/sim/crown.hpp"
#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/scene_random.hpp"
#include "forestinv/sim/stem_axis.hpp"
#include "forestinv/sim/stem_surface.hpp"

namespace forestinv::sim {

// Two leaders starting inside the stem just below fork_arc_m (arc length),
// diverging 10–25° each side of the axis, each with ~75 % of the stem radius
// there (their cross-sections add up to the stem's), tapering to a point near
// stem_top_m above the ground point.
void AppendForkLeaders(const StemAxis& axis, const StemSurface& surface, double fork_arc_m, double stem_top_m,
                       int stem_sides, uint32_t trunk_tag, uint32_t twig_tag, SceneRng* rng,
                       SceneGeometry* geometry);

// 3–6 (birch, ascending) or 2–4 (conifer, level) big branches from the lower
// third of the crown, each 35–50 % of the stem radius where it leaves; only
// branches thicker than 5 cm at the stem are made (thinner ones are part of
// the foliage clutter). Their thin outer parts are tagged twig_tag.
void AppendBigBranches(const StemAxis& axis, const StemSurface& surface, const CrownShape& crown,
                       double limit_arc_m, uint32_t trunk_tag, uint32_t twig_tag, SceneRng* rng,
                       SceneGeometry* geometry);

}  // namespace forestinv::sim
