#pragma once
// What one LiDAR beam returns: its footprint, mixed edge echoes, range noise,
// dropouts and intensity. Pure function of the scene, the beam's ray in the
// world and its counter-based random draws (beam_random.hpp).
//
// The footprint (beam_divergence_mrad, full angle) is sampled with the
// centre ray and four rays on its edge, at a per-beam random rotation; each
// sample carries a fifth of the beam's energy. The nearest hit defines the
// near surface; a sample belongs to it when its range is within
// kSameSurfaceM of the nearest, plus — when it hit the same surface (tag) —
// 1.5× the range spread a continuous surface tilted at the nearest sample's
// incidence angle gives across the footprint (so grazing ground and oblique
// walls are not taken for edges). Everything else — hits on other surfaces
// behind, and misses — is the far part.
//
//  * Whole footprint on the near surface: an ordinary return at the centre
//    ray's range.
//  * Footprint split (an edge: stem against background, branch against sky):
//    with probability kMaxMixedProbability · 4·w·(1 − w), w the near energy
//    share, and only when the far part hit something, the near and far echoes
//    merge into one at the energy-weighted mean range: a "ghost" between the
//    two surfaces, tagged kTagMixedEdge and labelled with the surface holding
//    the larger energy share (the near one on a tie). These are the points
//    trunk fitting must survive. Otherwise the sensor reports the stronger
//    echo (larger energy share, near on a tie) at that part's range — the
//    centre ray's when the centre is in that part, else the part's mean; a
//    stronger part made of misses returns nothing.
//
// The reported point always lies along the centre ray, as a real sensor
// reports the range along its nominal beam direction.
#include <Eigen/Core>
#include <cstdint>

#include "forestinv/sim/beam_random.hpp"
#include "forestinv/sim/ray_caster.hpp"
#include "forestinv/sim/scene_geometry.hpp"

namespace forestinv::sim {

// Livox-style point tags (livox_ros_driver2 CustomPoint.tag): bits 0-1 give
// the confidence that the point is noise by its spatial position; 0b10 is
// "moderate confidence". The simulator flags every merged edge echo so the
// truth is known; real sensors flag only some.
inline constexpr uint8_t kTagNormal = 0x00;
inline constexpr uint8_t kTagMixedEdge = 0x02;

struct BeamPhysics {
  float min_range_m = 0.1f;
  float max_range_m = 70.0f;
  float range_noise_m = 0.01f;  // 1-sigma
  float dropout_probability = 0.02f;
  float beam_divergence_rad = 0.002f;  // full angle; 0 casts the centre ray only
};

struct BeamReturn {
  bool valid = false;
  float range_m = 0;    // measured, with noise, along the centre ray
  float intensity = 0;  // 0..255 (Livox scale: 0-150 diffuse, 150-255 retro-reflective)
  uint8_t tag = kTagNormal;
  uint32_t surface = 0;  // SceneGeometry tag index of the surface it is labelled with
  bool dropped = false;  // lost to the random dropout (not for lack of a surface)
};

inline constexpr float kSameSurfaceM = 0.05f;
inline constexpr double kMaxMixedProbability = 0.5;

BeamReturn TraceBeam(const RayCaster& caster, const SceneGeometry& geometry,
                     const Eigen::Vector3f& origin_world, const Eigen::Vector3f& direction_world,
                     const BeamPhysics& physics, const BeamRandom& random);

// Intensity (0..255) of an echo from a surface of Lambertian albedo
// `reflectivity` at `range_m` and incidence cosine `cos_incidence`, before noise.
float EchoIntensity(float reflectivity, float cos_incidence, float range_m);

}  // namespace forestinv::sim
