#pragma once
// Tree crowns as clouds of foliage spheres (needle or leaf clumps, twigs)
// inside a species-like envelope that follows the stem axis.
#include <cstdint>
#include <string>

#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/stem_axis.hpp"

namespace forestinv::sim {

enum class Species { kBirch, kConifer };

// "birch" | "conifer"; throws Error naming the key otherwise.
Species ParseSpecies(const std::string& name);

struct CrownShape {
  Species species = Species::kBirch;
  double base_height_m = 8;  // crown base above the stem's ground point
  double top_height_m = 18;  // crown top above the stem's ground point
  double radius_m = 2;       // widest horizontal radius of the envelope

  // Envelope radius (m) at height_m above the ground point; 0 outside the crown.
  // Birch: an ovoid, widest a little below mid-crown. Conifer: a cone, widest
  // just above the crown base.
  double RadiusAt(double height_m) const;
  double VolumeM3() const;
};

struct CrownStats {
  int clumps = 0;
  int twig_spheres = 0;
};

// Appends the crown's foliage spheres around `axis` (heights measured from
// axis.Base()). Clumps (3–12 cm) fill the outer shell of the envelope, where
// real foliage sits, at a count proportional to the crown volume; twigs are
// chains of 1–2 cm spheres from near the stem outwards. All spheres get `tag`.
CrownStats AppendCrown(const CrownShape& crown, const StemAxis& axis, uint32_t tag, uint64_t seed,
                       SceneGeometry* geometry);

}  // namespace forestinv::sim
