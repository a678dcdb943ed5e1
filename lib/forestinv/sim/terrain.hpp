#pragma once
// The simulated ground surface: a tilted plane plus smooth undulation and
// micro-relief, as a continuous height field (for the platform to follow and
// for the true DEM) and as a triangle mesh (for ray casting).
#include <Eigen/Core>
#include <cstdint>

#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

class Terrain {
 public:
  Terrain(const config::SceneOptions& options, uint64_t seed);
  // Ground height (m) at world x, y; defined everywhere, smooth.
  double HeightAt(double x_m, double y_m) const;
  // Upward unit normal of the height field.
  Eigen::Vector3d NormalAt(double x_m, double y_m) const;
  // Half extents of the meshed area: plot half size + margin (m).
  double HalfExtentX() const;
  double HalfExtentY() const;
  // Appends the ground mesh (class ground) over the meshed area.
  void AppendMesh(SceneGeometry* geometry) const;

 private:
  // Height and its gradient (dz/dx, dz/dy) in one pass; HeightAt and NormalAt
  // share it so the normal is the exact derivative of the height.
  double HeightAndGradient(double x_m, double y_m, Eigen::Vector2d* gradient) const;

  config::SceneOptions options_;
  uint64_t seed_;
  // Undulation: a few sinusoids with seeded directions and phases.
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  Wave waves_[6];
  double slope_gx_ = 0, slope_gy_ = 0;  // dz/dx, dz/dy of the mean plane
  // Micro-relief: seeded gradient noise, two octaves.
  uint64_t noise_seed_ = 0;
  double micro_gain_m_ = 0;  // scales the noise so its peaks reach about micro_relief_m
};

}  // namespace forestinv::sim
