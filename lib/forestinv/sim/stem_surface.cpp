#include "forestinv/sim/stem_surface.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBreastHeightM = 1.3;
// Buttress e-folding length: root swelling is mostly gone by ~1 m.
constexpr double kFlareDecayM = 0.3;
// Below breast height the taper curve is continued linearly, capped at +10 %
// at the ground, so small trees do not get bottle-shaped bases.
constexpr double kMaxBaseTaperGain = 0.10;

}  // namespace

StemSurface::StemSurface(const StemShape& shape) : shape_(shape) {
  major_scale_ = 1.0 / std::sqrt(1.0 - std::clamp(shape.ellipticity, 0.0, 0.9));
  flare_at_bh_ = FlareFactor(kBreastHeightM);
  SceneRng rng(shape.bark_seed, SceneStream::kTree, 0xba4c);
  ridge_norm_ = 0;
  for (int i = 0; i < kNumRidges; ++i) {
    Ridge& r = ridges_[i];
    // Primary ridges: as narrow as the mesh can carry (3–4 ring points per
    // ridge; finer ones would alias). Even so they are ~10 cm apart, wider
    // than real furrows, so a tape bridges little: the tape girth stays within
    // a millimetre of the mean one (below the range noise of any LiDAR).
    // Secondary: a broad 3–6-lobed unevenness of the stem.
    const int n = std::max(12, shape.ring_sides);
    if (i == 0) {
      r.lobes = n / 4 + static_cast<int>(rng.Index(static_cast<uint64_t>(n / 3 - n / 4 + 1)));
      r.amplitude = 1.0;
    } else {
      r.lobes = 3 + static_cast<int>(rng.Index(4));
      r.amplitude = rng.Uniform(0.3, 0.6);
    }
    r.phase = rng.Uniform(0, 2 * kPi);
    r.spiral_rad_per_m = rng.Uniform(-0.6, 0.6);
    r.fade_rad_per_m = rng.Uniform(2.0, 6.0);
    r.fade_phase = rng.Uniform(0, 2 * kPi);
    ridge_norm_ += r.amplitude;
  }
}

double StemSurface::FlareFactor(double s_m) const {
  return 1.0 + shape_.buttress_flare * std::exp(-std::max(s_m, 0.0) / kFlareDecayM);
}

double StemSurface::TaperFactor(double s_m) const {
  const double span = shape_.length_m - kBreastHeightM;
  if (s_m >= shape_.length_m) return 0.0;
  if (s_m >= kBreastHeightM) return std::pow((shape_.length_m - s_m) / span, shape_.taper_exponent);
  // Slope of (1 − (s − 1.3)/span)^p at 1.3 is −p/span.
  const double below = kBreastHeightM - std::max(s_m, 0.0);
  return 1.0 + std::min(kMaxBaseTaperGain, shape_.taper_exponent * below / span);
}

double StemSurface::NominalRadiusAt(double s_m) const {
  return shape_.r_bh_m * TaperFactor(s_m) * FlareFactor(s_m) / flare_at_bh_;
}

double StemSurface::BarkRelief(double s_m, double theta_rad) const {
  if (shape_.bark_roughness_m <= 0) return 0.0;
  // Each ridge system is ((1 + cos)/2)²: narrow ridges between wide furrows,
  // mean 3/8 around the stem. Subtracting the weighted mean keeps the mean
  // radius nominal; the sum lies in [−3/8, 5/8] of the amplitude.
  double sum = 0, mean = 0;
  for (const Ridge& r : ridges_) {
    const double fade = 0.8 + 0.2 * std::cos(r.fade_rad_per_m * s_m + r.fade_phase);
    const double c = 0.5 * (1 + std::cos(r.lobes * theta_rad + r.phase + r.spiral_rad_per_m * s_m));
    sum += r.amplitude * fade * c * c;
    mean += r.amplitude * fade * 0.375;
  }
  return shape_.bark_roughness_m * (sum - mean) / (0.625 * ridge_norm_);
}

double StemSurface::RadiusAt(double s_m, double theta_rad) const {
  const double r = NominalRadiusAt(s_m);
  if (r <= 0) return 0.0;
  const double a = MajorFor(r), b = MinorFor(r);
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  // Polar form of the ellipse about its centre.
  const double r_ellipse = a * b / std::sqrt(b * b * c * c + a * a * s * s);
  // Relief shrinks with the stem so thin tops stay well-formed.
  const double relief = BarkRelief(s_m, theta_rad) * std::min(1.0, r / shape_.r_bh_m);
  return std::max(0.2 * r_ellipse, r_ellipse + relief);
}

}  // namespace forestinv::sim
