#pragma once
// The simulated forest plot (simulate config section "scene").
#include <string>

namespace forestinv::config {

struct SceneOptions {
  // Plot extent, centred on the origin (m). Trees are placed inside; terrain
  // extends `margin_m` further so the sensor sees ground at the plot edge.
  double plot_size_x_m = 25.0;
  double plot_size_y_m = 25.0;
  double margin_m = 10.0;
  // Terrain: a tilted plane (mean slope and the azimuth it faces, deg), plus
  // smooth undulation and micro-relief.
  double slope_deg = 0.0;
  double slope_azimuth_deg = 0.0;
  double undulation_amplitude_m = 0.3;
  double undulation_wavelength_m = 15.0;
  double micro_relief_m = 0.03;
  double terrain_cell_m = 0.25;  // triangle size of the terrain mesh
  // Trees: placement process and density.
  std::string placement = "random";  // random | regular | clustered
  double density_stems_per_ha = 400.0;
  double min_spacing_m = 1.0;        // no two stems closer than this
  std::string species = "birch";     // birch | conifer: crown envelope and branching
  // DBH ~ Weibull(shape, scale) truncated to [dbh_min_cm, dbh_max_cm].
  double dbh_weibull_shape = 3.0;
  double dbh_weibull_scale_cm = 25.0;
  double dbh_min_cm = 14.0;
  double dbh_max_cm = 33.0;
  // Height–diameter curve (Näslund): h = 1.3 + d² / (a + b·d)², d in cm.
  double hd_naslund_a = 1.6;
  double hd_naslund_b = 0.21;
  // Stem form.
  double lean_max_deg = 5.0;
  double sweep_max_m = 0.05;        // lateral bow of the stem at mid-height
  double ellipticity_max = 0.08;    // 1 - minor/major axis of the cross-section
  double bark_roughness_mm = 3.0;   // amplitude of radial bark relief
  double buttress_flare = 0.3;      // extra radius fraction at the ground, decaying by ~1 m
  double fork_fraction = 0.05;      // share of trees that fork above breast height
  double crown_base_fraction = 0.45;  // crown base height / tree height
  // Understory clutter.
  double shrubs_per_100m2 = 4.0;
  double saplings_per_100m2 = 2.0;
  double grass_blades_per_m2 = 20.0;
  double logs_per_ha = 20.0;
  double rocks_per_ha = 30.0;
  // Wind in the foliage (sim::Wind): sway amplitude (m, 0: still air) and period (s).
  double wind_sway_m = 0.0;
  double wind_period_s = 4.0;

  template <class V>
  void Visit(V& v) {
    v("plot_size_x_m", plot_size_x_m, "plot extent along x (m)");
    v("plot_size_y_m", plot_size_y_m, "plot extent along y (m)");
    v("margin_m", margin_m, "terrain beyond the plot edge (m)");
    v("slope_deg", slope_deg, "mean terrain slope (deg, 0-30)");
    v("slope_azimuth_deg", slope_azimuth_deg, "direction the slope descends towards (deg from +x)");
    v("undulation_amplitude_m", undulation_amplitude_m, "amplitude of smooth terrain undulation (m)");
    v("undulation_wavelength_m", undulation_wavelength_m, "wavelength of the undulation (m)");
    v("micro_relief_m", micro_relief_m, "amplitude of small-scale ground roughness (m)");
    v("terrain_cell_m", terrain_cell_m, "terrain mesh cell size (m)");
    v("placement", placement, "tree placement: random | regular | clustered");
    v("density_stems_per_ha", density_stems_per_ha, "tree density (stems/ha)");
    v("min_spacing_m", min_spacing_m, "minimum distance between stems (m)");
    v("species", species, "crown and branching form: birch | conifer");
    v("dbh_weibull_shape", dbh_weibull_shape, "Weibull shape of the DBH distribution");
    v("dbh_weibull_scale_cm", dbh_weibull_scale_cm, "Weibull scale of the DBH distribution (cm)");
    v("dbh_min_cm", dbh_min_cm, "smallest DBH (cm)");
    v("dbh_max_cm", dbh_max_cm, "largest DBH (cm)");
    v("hd_naslund_a", hd_naslund_a, "Näslund height curve a");
    v("hd_naslund_b", hd_naslund_b, "Näslund height curve b");
    v("lean_max_deg", lean_max_deg, "largest stem lean (deg)");
    v("sweep_max_m", sweep_max_m, "largest lateral bow of a stem (m)");
    v("ellipticity_max", ellipticity_max, "largest 1 - minor/major of the stem section");
    v("bark_roughness_mm", bark_roughness_mm, "bark relief amplitude (mm)");
    v("buttress_flare", buttress_flare, "extra radius fraction at the stem base");
    v("fork_fraction", fork_fraction, "share of trees forking above breast height");
    v("crown_base_fraction", crown_base_fraction, "crown base height as a fraction of tree height");
    v("shrubs_per_100m2", shrubs_per_100m2, "understory shrubs per 100 m2");
    v("saplings_per_100m2", saplings_per_100m2, "saplings (thin stems, < 7 cm) per 100 m2");
    v("grass_blades_per_m2", grass_blades_per_m2, "grass tufts per m2");
    v("logs_per_ha", logs_per_ha, "fallen logs per ha");
    v("rocks_per_ha", rocks_per_ha, "rocks per ha");
    v("wind_sway_m", wind_sway_m, "how far wind moves the foliage (m, 0: still air)");
    v("wind_period_s", wind_period_s, "period of the crowns' sway (s)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
