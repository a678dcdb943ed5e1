#include "forestinv/config/sim_scene_options.hpp"

#include <cmath>
#include <sstream>

namespace forestinv::config {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Collects the first failed rule; later rules are skipped so the message names
// exactly one key. Comparisons are written as !(lo <= x && x <= hi) so NaN fails.
class Rules {
 public:
  bool ok() const { return why_.empty(); }
  const std::string& why() const { return why_; }

  void InRange(const char* key, double value, double lo, double hi) {
    if (!ok() || (value >= lo && value <= hi)) return;
    Fail(key, "must be in [" + Num(lo) + ", " + Num(hi) + "]", value);
  }
  // lo < value <= hi: sizes and scales that must not be zero.
  void Positive(const char* key, double value, double hi) {
    if (!ok() || (value > 0 && value <= hi)) return;
    Fail(key, "must be > 0 and <= " + Num(hi), value);
  }
  void Require(bool condition, const std::string& message) {
    if (ok() && !condition) why_ = message;
  }

 private:
  static std::string Num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  void Fail(const char* key, const std::string& rule, double value) {
    why_ = std::string(key) + ": " + rule + " (got " + Num(value) + ")";
  }
  std::string why_;
};

// Näslund height (m) at diameter d (cm), as the generator uses it.
double NaslundHeightM(double a, double b, double d_cm) {
  const double denom = a + b * d_cm;
  return 1.3 + d_cm * d_cm / (denom * denom);
}

}  // namespace

bool SceneOptions::Check(std::string* why) const {
  Rules r;
  // Float vertices: ~1000 m keeps sub-0.1 mm resolution on stems.
  r.Positive("plot_size_x_m", plot_size_x_m, 1000.0);
  r.Positive("plot_size_y_m", plot_size_y_m, 1000.0);
  r.InRange("margin_m", margin_m, 0.0, 200.0);
  r.InRange("slope_deg", slope_deg, 0.0, 30.0);
  r.InRange("slope_azimuth_deg", slope_azimuth_deg, -360.0, 360.0);
  r.InRange("undulation_amplitude_m", undulation_amplitude_m, 0.0, 10.0);
  r.Positive("undulation_wavelength_m", undulation_wavelength_m, 1000.0);
  r.Require(!(undulation_wavelength_m < 2.0),
            "undulation_wavelength_m: must be >= 2 (micro_relief_m models shorter relief)");
  r.InRange("micro_relief_m", micro_relief_m, 0.0, 0.5);
  r.InRange("terrain_cell_m", terrain_cell_m, 0.02, 5.0);
  if (r.ok()) {
    // The mesh is a dense grid: refuse sizes that would not fit in memory.
    const double nx = (plot_size_x_m + 2 * margin_m) / terrain_cell_m;
    const double ny = (plot_size_y_m + 2 * margin_m) / terrain_cell_m;
    r.Require(nx * ny <= 2.0e7, "terrain_cell_m: too small for the plot (more than 2e7 cells)");
  }
  r.Require(placement == "random" || placement == "regular" || placement == "clustered",
            "placement: must be random, regular or clustered (got \"" + placement + "\")");
  r.InRange("density_stems_per_ha", density_stems_per_ha, 0.0, 10000.0);
  r.InRange("min_spacing_m", min_spacing_m, 0.0, 50.0);
  r.Require(species == "birch" || species == "conifer",
            "species: must be birch or conifer (got \"" + species + "\")");
  r.Positive("dbh_weibull_shape", dbh_weibull_shape, 50.0);
  r.Positive("dbh_weibull_scale_cm", dbh_weibull_scale_cm, 500.0);
  r.InRange("wind_sway_m", wind_sway_m, 0.0, 5.0);
  r.InRange("wind_period_s", wind_period_s, 0.2, 600.0);
  r.InRange("dbh_min_cm", dbh_min_cm, 1.0, 200.0);
  r.InRange("dbh_max_cm", dbh_max_cm, 1.0, 200.0);
  r.Require(!(dbh_min_cm >= dbh_max_cm), "dbh_min_cm: must be < dbh_max_cm");
  // Stems must not intersect each other: the hard core is at least the largest
  // diameter (the generator also widens it by the buttress flare).
  r.Require(!(min_spacing_m < dbh_max_cm / 100.0),
            "min_spacing_m: must be >= dbh_max_cm / 100 so stems cannot intersect");
  if (r.ok() && density_stems_per_ha > 0 && min_spacing_m > 0) {
    // Random sequential packing of hard discs jams near 55 % coverage; stay
    // clear of it so placement always reaches the requested density.
    const double coverage = density_stems_per_ha / 1e4 * kPi * 0.25 * min_spacing_m * min_spacing_m;
    r.Require(coverage <= 0.45, "density_stems_per_ha: too dense for min_spacing_m (discs would cover " +
                                    std::to_string(static_cast<int>(coverage * 100)) +
                                    " % of the plot, max 45 %)");
  }
  r.InRange("hd_naslund_a", hd_naslund_a, 0.0, 100.0);
  r.Positive("hd_naslund_b", hd_naslund_b, 10.0);
  if (r.ok()) {
    const double h_small = NaslundHeightM(hd_naslund_a, hd_naslund_b, dbh_min_cm);
    const double h_large = NaslundHeightM(hd_naslund_a, hd_naslund_b, dbh_max_cm);
    r.Require(h_small >= 3.0, "hd_naslund_a: trees at dbh_min_cm would be lower than 3 m (" +
                                  std::to_string(h_small) + " m)");
    r.Require(h_large <= 80.0, "hd_naslund_b: trees at dbh_max_cm would be taller than 80 m (" +
                                   std::to_string(h_large) + " m)");
  }
  r.InRange("lean_max_deg", lean_max_deg, 0.0, 30.0);
  r.InRange("sweep_max_m", sweep_max_m, 0.0, 1.0);
  r.InRange("ellipticity_max", ellipticity_max, 0.0, 0.5);
  r.InRange("bark_roughness_mm", bark_roughness_mm, 0.0, 30.0);
  r.InRange("buttress_flare", buttress_flare, 0.0, 2.0);
  r.InRange("fork_fraction", fork_fraction, 0.0, 1.0);
  r.InRange("crown_base_fraction", crown_base_fraction, 0.05, 0.95);
  r.InRange("shrubs_per_100m2", shrubs_per_100m2, 0.0, 100.0);
  r.InRange("saplings_per_100m2", saplings_per_100m2, 0.0, 100.0);
  r.InRange("grass_blades_per_m2", grass_blades_per_m2, 0.0, 1000.0);
  r.InRange("logs_per_ha", logs_per_ha, 0.0, 2000.0);
  r.InRange("rocks_per_ha", rocks_per_ha, 0.0, 5000.0);
  if (!r.ok() && why != nullptr) *why = r.why();
  return r.ok();
}

}  // namespace forestinv::config
