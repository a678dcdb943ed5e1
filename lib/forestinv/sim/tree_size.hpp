#pragma once
// Stand-level size models: the DBH distribution and the height–diameter curve
// every generated tree draws from.
#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {

// DBH (cm) from Weibull(dbh_weibull_shape, dbh_weibull_scale_cm) truncated to
// [dbh_min_cm, dbh_max_cm], by inverting the CDF over the truncated range.
double DrawDbhCm(const config::SceneOptions& options, SceneRng* rng);

// Näslund (1936) height curve h = 1.3 + d² / (a + b·d)² (d in cm, h in m).
double NaslundHeightM(const config::SceneOptions& options, double dbh_cm);

// Height (m) for a stem of dbh_cm: the Näslund curve with ±5 % uniform
// tree-to-tree scatter.
double DrawHeightM(const config::SceneOptions& options, double dbh_cm, SceneRng* rng);

// An upper bound on a stem's horizontal reach from its ground point within
// the lowest `height_m` (m): widest base radius (flare, ellipticity, relief)
// plus the largest lean and sweep offsets. Placement keeps this much extra
// clearance from the platform path.
double MaxStemReachM(const config::SceneOptions& options, double height_m);

}  // namespace forestinv::sim
