#pragma once
// The outer surface of a stem around its axis: radius as a function of arc
// length s (taper, buttress flare) and of the angle around the axis
// (elliptical section, bark relief). Pure function; the mesher samples it.
#include <cstdint>

namespace forestinv::sim {

struct StemShape {
  double r_bh_m = 0.125;          // nominal radius at breast height (before ellipse and relief)
  double length_m = 18.0;         // arc length from the ground to the apex
  double taper_exponent = 0.7;    // r ∝ (L − s)^p above breast height
  double buttress_flare = 0.3;    // extra radius fraction at the ground
  double ellipticity = 0.0;       // 1 − minor/major of the section
  double bark_roughness_m = 0.0;  // largest radial relief (m)
  int ring_sides = 32;            // points per mesh ring: sets how narrow bark ridges can be
  uint64_t bark_seed = 0;
};

class StemSurface {
 public:
  explicit StemSurface(const StemShape& shape);

  // Taper × flare, normalised so that NominalRadiusAt(1.3) == r_bh_m; constant
  // below the ground (s < 0); 0 at and above the apex.
  double NominalRadiusAt(double s_m) const;
  // Distance (m) from the axis to the surface at arc length s and angle θ
  // (rad, counter-clockwise about the axis from the major axis of the section).
  double RadiusAt(double s_m, double theta_rad) const;
  // Radial bark relief (m), within ±bark_roughness_m, zero mean around the stem.
  double BarkRelief(double s_m, double theta_rad) const;
  // Semi-axes of the smooth elliptical section for a nominal radius r: equal
  // area to the circle of radius r, minor/major = 1 − ellipticity.
  double MajorFor(double r_m) const { return r_m * major_scale_; }
  double MinorFor(double r_m) const { return r_m / major_scale_; }
  const StemShape& Shape() const { return shape_; }

 private:
  double FlareFactor(double s_m) const;
  double TaperFactor(double s_m) const;

  StemShape shape_;
  double major_scale_ = 1;  // 1/√(1 − e)
  double flare_at_bh_ = 1;
  // Bark relief: two ridge systems, each periodic around the stem, slowly
  // spiralling and fading in and out along it.
  struct Ridge {
    int lobes;
    double amplitude, phase, spiral_rad_per_m, fade_rad_per_m, fade_phase;
  };
  static constexpr int kNumRidges = 2;
  Ridge ridges_[kNumRidges];
  double ridge_norm_ = 1;
};

}  // namespace forestinv::sim
