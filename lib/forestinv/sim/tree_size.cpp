#include "forestinv/sim/tree_size.hpp"

#include <algorithm>
#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WeibullCdf(double d, double shape, double scale) {
  return 1.0 - std::exp(-std::pow(d / scale, shape));
}

}  // namespace

double DrawDbhCm(const config::SceneOptions& options, SceneRng* rng) {
  const double k = options.dbh_weibull_shape, lambda = options.dbh_weibull_scale_cm;
  const double f_lo = WeibullCdf(options.dbh_min_cm, k, lambda);
  const double f_hi = WeibullCdf(options.dbh_max_cm, k, lambda);
  // When the range lies far in the tail the CDF difference underflows; the
  // density is then nearly flat over [min, max] at the resolution that matters.
  if (!(f_hi - f_lo > 1e-12)) return rng->Uniform(options.dbh_min_cm, options.dbh_max_cm);
  const double f = rng->Uniform(f_lo, f_hi);
  const double d = lambda * std::pow(-std::log1p(-f), 1.0 / k);
  return std::clamp(d, options.dbh_min_cm, options.dbh_max_cm);
}

double NaslundHeightM(const config::SceneOptions& options, double dbh_cm) {
  const double denom = options.hd_naslund_a + options.hd_naslund_b * dbh_cm;
  return 1.3 + dbh_cm * dbh_cm / (denom * denom);
}

double DrawHeightM(const config::SceneOptions& options, double dbh_cm, SceneRng* rng) {
  return NaslundHeightM(options, dbh_cm) * rng->Uniform(0.95, 1.05);
}

double MaxStemReachM(const config::SceneOptions& options, double height_m) {
  const double r_bh = options.dbh_max_cm / 200.0;
  // Taper makes the base a few percent wider than breast height; the flare
  // adds buttress_flare; the elliptical section's major axis is r/√(1−e).
  const double r_base =
      r_bh * 1.12 * (1.0 + options.buttress_flare) / std::sqrt(1.0 - options.ellipticity_max) +
      options.bark_roughness_mm / 1000.0;
  const double lean = height_m * std::tan(options.lean_max_deg * kPi / 180.0);
  return r_base + lean + options.sweep_max_m;
}

}  // namespace forestinv::sim
