#pragma once
// Meshing of a main stem: rings perpendicular to the axis, dense below 3 m
// (breast height is where inventory measures) and coarser above, each ring
// sampling the stem surface at evenly spaced angles.
#include <cstddef>
#include <cstdint>

#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/stem_axis.hpp"
#include "forestinv/sim/stem_surface.hpp"

namespace forestinv::sim {

// Stems and branches thinner than this (diameter 5 cm) are twigs: class
// foliage by the project's convention (see core/semantic_class.hpp).
inline constexpr double kTrunkMinRadiusM = 0.025;
// Ring spacing: 5 cm up to 3 m of arc length (on a 1.3 m grid, so a ring lies
// exactly at breast height), 25 cm above.
inline constexpr double kFineRingStepM = 0.05;
inline constexpr double kFineRingTopM = 3.0;
inline constexpr double kCoarseRingStepM = 0.25;

struct StemMeshRange {
  size_t first_triangle = 0, end_triangle = 0;  // the stem's triangles in the geometry
  int sides = 0;
  int rings = 0;
};

// Number of ring points for a stem of breast-height radius r: a chord sags at
// most ~1 mm from the true section (then the girth scale splits that ±), 24–40.
int StemSides(double r_bh_m);

struct StemMeshSpec {
  double embed_m = 0.3;          // the mesh starts this far (arc length) below the ground point
  double stop_arc_m = 0;         // last ring at or below this arc length; 0: up to the apex
  double apex_arc_m = 0;         // the closing cone's tip (arc length); 0: the stem apex
  double major_azimuth_rad = 0;  // horizontal direction of the section's major axis
  uint32_t trunk_tag = 0, twig_tag = 0;
};

// Appends the stem from −embed_m to its top, capped at both ends.
StemMeshRange AppendStemMesh(const StemAxis& axis, const StemSurface& surface, const StemMeshSpec& spec,
                             SceneGeometry* geometry);

}  // namespace forestinv::sim
