#include "forestinv/sim/beam_return.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace forestinv::sim {

namespace {

constexpr int kMaxSamples = 5;  // centre + 4 on the footprint edge

// Random streams of one beam; each draw has its own so adding a draw never
// shifts the others.
enum Stream : uint32_t {
  kDropoutStream = 0,
  kFootprintRotationStream = 1,
  kMixStream = 2,
  kRangeNoiseStream = 3,      // and 4 (Box–Muller)
  kIntensityNoiseStream = 5,  // and 6
};

// Livox maps diffuse targets of 0-100 % reflectivity onto 0-150.
constexpr float kDiffuseFullScale = 150.0f;
// Drivers report range-compensated reflectivity, but weak far echoes still
// read low; this residual falloff halves the value at 25 m.
constexpr float kFalloffRangeM = 25.0f;
constexpr float kIntensityNoise = 3.0f;  // 1-sigma, in 0..255 counts
// Incidence tangent cap for the continuous-surface spread: beyond ~89.4° a
// surface is edge-on and counts as an edge.
constexpr float kMaxIncidenceTan = 100.0f;
// The spread above is first order in the footprint angle and falls short at
// steep incidence; the margin keeps a tilted wall from reading as an edge.
constexpr float kSpreadMargin = 1.5f;

struct Sample {
  RayHit hit;
  float intensity = 0;  // EchoIntensity of this sample's surface, before noise
};

// Two unit vectors perpendicular to d and to each other.
void PerpendicularBasis(const Eigen::Vector3f& d, Eigen::Vector3f* u, Eigen::Vector3f* v) {
  const Eigen::Vector3f helper =
      std::abs(d.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
  *u = d.cross(helper).normalized();
  *v = d.cross(*u);
}

struct Group {
  int count = 0;
  float range_sum = 0;
  float intensity_sum = 0;
  uint32_t surface = 0;     // label of the group's first sample (centre ray first)
  float centre_range = -1;  // the centre ray's range when it is in the group

  void Add(const Sample& s, bool is_centre) {
    if (count == 0) surface = s.hit.tag;
    if (is_centre) centre_range = s.hit.range_m;
    ++count;
    range_sum += s.hit.range_m;
    intensity_sum += s.intensity;
  }
  float MeanRange() const { return range_sum / static_cast<float>(count); }
  // Where the part's own echo peaks: on the beam axis when the axis lies on
  // it (a sloped surface's mean range over a partial footprint is biased).
  float EchoRange() const { return centre_range >= 0 ? centre_range : MeanRange(); }
  float MeanIntensity() const { return intensity_sum / static_cast<float>(count); }
};

}  // namespace

float EchoIntensity(float reflectivity, float cos_incidence, float range_m) {
  const float falloff = 1.0f / (1.0f + (range_m / kFalloffRangeM) * (range_m / kFalloffRangeM));
  const float value = kDiffuseFullScale * reflectivity * std::max(cos_incidence, 0.0f) * falloff;
  return std::min(std::max(value, 0.0f), 255.0f);
}

BeamReturn TraceBeam(const RayCaster& caster, const SceneGeometry& geometry,
                     const Eigen::Vector3f& origin_world, const Eigen::Vector3f& direction_world,
                     const BeamPhysics& physics, const BeamRandom& random) {
  BeamReturn out;
  if (random.Uniform(kDropoutStream) < physics.dropout_probability) {
    out.dropped = true;
    return out;
  }

  Sample samples[kMaxSamples];
  int num_samples = 1;
  samples[0].hit = caster.Cast(origin_world, direction_world, physics.max_range_m);
  const float tan_half = std::tan(0.5f * physics.beam_divergence_rad);
  if (physics.beam_divergence_rad > 0) {
    Eigen::Vector3f u, v;
    PerpendicularBasis(direction_world, &u, &v);
    const double rotation = 6.283185307179586 * random.Uniform(kFootprintRotationStream);
    for (int k = 0; k < 4; ++k) {
      const double phi = rotation + 1.5707963267948966 * k;
      const Eigen::Vector3f offset =
          static_cast<float>(std::cos(phi)) * u + static_cast<float>(std::sin(phi)) * v;
      const Eigen::Vector3f d = (direction_world + tan_half * offset).normalized();
      samples[num_samples++].hit = caster.Cast(origin_world, d, physics.max_range_m);
    }
  }

  int nearest = -1;
  for (int i = 0; i < num_samples; ++i) {
    Sample& s = samples[i];
    if (!s.hit.hit) continue;
    const float cos_incidence = -s.hit.normal.dot(direction_world);
    s.intensity =
        EchoIntensity(geometry.tags[s.hit.tag].reflectivity, cos_incidence, s.hit.range_m);
    if (nearest < 0 || s.hit.range_m < samples[nearest].hit.range_m) nearest = i;
  }
  if (nearest < 0) return out;  // nothing within max range

  // Range spread a continuous surface shows across the footprint: footprint
  // diameter × tan(incidence) at the nearest sample.
  const RayHit& near_hit = samples[nearest].hit;
  const float cos_near = std::max(-near_hit.normal.dot(direction_world), 1e-6f);
  const float tan_near =
      std::min(std::sqrt(std::max(1.0f - cos_near * cos_near, 0.0f)) / cos_near, kMaxIncidenceTan);
  const float continuous_spread_m = 2.0f * near_hit.range_m * tan_half * tan_near;

  Group near_group, far_group;
  for (int i = 0; i < num_samples; ++i) {
    const RayHit& h = samples[i].hit;
    if (!h.hit) continue;
    const float behind_m = h.range_m - near_hit.range_m;
    const float allowance_m =
        kSameSurfaceM + (h.tag == near_hit.tag ? kSpreadMargin * continuous_spread_m : 0.0f);
    const bool on_near = behind_m <= allowance_m;
    if (on_near) {
      near_group.Add(samples[i], i == 0);
    } else {
      far_group.Add(samples[i], i == 0);
    }
  }

  float range_m = 0, intensity = 0;
  const float n = static_cast<float>(num_samples);
  if (near_group.count == num_samples) {  // every sample hit, the centre included
    range_m = samples[0].hit.range_m;
    intensity = samples[0].intensity;
    out.surface = samples[0].hit.tag;
  } else {
    // The beam straddles an edge: shares of the pulse energy per part.
    const float w_near = static_cast<float>(near_group.count) / n;
    const float w_far = static_cast<float>(far_group.count) / n;
    const float w_miss = 1.0f - w_near - w_far;
    const double mix_probability = kMaxMixedProbability * 4.0 * w_near * (1.0 - w_near);
    if (far_group.count > 0 && random.Uniform(kMixStream) < mix_probability) {
      range_m =
          (w_near * near_group.EchoRange() + w_far * far_group.EchoRange()) / (w_near + w_far);
      intensity = w_near * near_group.MeanIntensity() + w_far * far_group.MeanIntensity();
      out.surface = w_far > w_near ? far_group.surface : near_group.surface;
      out.tag = kTagMixedEdge;
    } else if (w_near >= w_far && w_near >= w_miss) {
      range_m = near_group.EchoRange();
      intensity = w_near * near_group.MeanIntensity();
      out.surface = near_group.surface;
    } else if (w_far > w_near && w_far >= w_miss) {
      range_m = far_group.EchoRange();
      intensity = w_far * far_group.MeanIntensity();
      out.surface = far_group.surface;
    } else {
      return out;  // most of the pulse went nowhere: too weak an echo
    }
  }

  range_m += physics.range_noise_m * static_cast<float>(random.Normal(kRangeNoiseStream));
  if (range_m < physics.min_range_m || range_m > physics.max_range_m) return out;
  intensity += kIntensityNoise * static_cast<float>(random.Normal(kIntensityNoiseStream));
  out.valid = true;
  out.range_m = range_m;
  out.intensity = std::min(std::max(intensity, 0.0f), 255.0f);
  return out;
}

}  // namespace forestinv::sim
