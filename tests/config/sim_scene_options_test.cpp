#include "forestinv/config/sim_scene_options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace forestinv::config {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string WhyOf(const std::function<void(SceneOptions&)>& change) {
  SceneOptions o;
  change(o);
  std::string why;
  if (o.Check(&why)) return "";
  return why;
}

TEST(SimSceneOptionsTest, DefaultsPass) {
  std::string why;
  EXPECT_TRUE(SceneOptions().Check(&why)) << why;
  EXPECT_TRUE(SceneOptions().Check(nullptr));
}

TEST(SimSceneOptionsTest, OutOfRangeValuesAreRejectedNamingTheKey) {
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.slope_deg = 31; }), StartsWith("slope_deg: must be"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.slope_deg = -1; }), StartsWith("slope_deg:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.slope_deg = std::nan(""); }), StartsWith("slope_deg:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.plot_size_x_m = 0; }), StartsWith("plot_size_x_m: must be > 0"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.plot_size_y_m = -5; }), StartsWith("plot_size_y_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.margin_m = -1; }), StartsWith("margin_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.terrain_cell_m = 0; }), StartsWith("terrain_cell_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) {
                o.plot_size_x_m = 1000;
                o.plot_size_y_m = 1000;
                o.terrain_cell_m = 0.1;
              }),
              StartsWith("terrain_cell_m: too small"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.undulation_wavelength_m = 0; }),
              StartsWith("undulation_wavelength_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.micro_relief_m = 2; }), StartsWith("micro_relief_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.placement = "hex"; }),
              AllOf(StartsWith("placement:"), HasSubstr("\"hex\"")));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.species = "oak"; }), StartsWith("species:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.density_stems_per_ha = -1; }),
              StartsWith("density_stems_per_ha:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.dbh_weibull_shape = 0; }), StartsWith("dbh_weibull_shape:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.dbh_weibull_scale_cm = -3; }),
              StartsWith("dbh_weibull_scale_cm:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) {
                o.dbh_min_cm = 30;
                o.dbh_max_cm = 20;
              }),
              StartsWith("dbh_min_cm: must be < dbh_max_cm"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.dbh_min_cm = 0; }), StartsWith("dbh_min_cm:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.min_spacing_m = 0.2; }), StartsWith("min_spacing_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) {
                o.density_stems_per_ha = 5000;
                o.min_spacing_m = 1.5;
              }),
              StartsWith("density_stems_per_ha: too dense"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.hd_naslund_b = 0; }), StartsWith("hd_naslund_b:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.hd_naslund_a = 20; }), StartsWith("hd_naslund_a: trees at"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.lean_max_deg = 45; }), StartsWith("lean_max_deg:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.sweep_max_m = -0.1; }), StartsWith("sweep_max_m:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.ellipticity_max = 0.9; }), StartsWith("ellipticity_max:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.bark_roughness_mm = -1; }), StartsWith("bark_roughness_mm:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.buttress_flare = 5; }), StartsWith("buttress_flare:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.fork_fraction = 1.5; }), StartsWith("fork_fraction:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.crown_base_fraction = 1.0; }),
              StartsWith("crown_base_fraction:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.shrubs_per_100m2 = -1; }), StartsWith("shrubs_per_100m2:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.saplings_per_100m2 = -1; }), StartsWith("saplings_per_100m2:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.grass_blades_per_m2 = -1; }), StartsWith("grass_blades_per_m2:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.logs_per_ha = -1; }), StartsWith("logs_per_ha:"));
  EXPECT_THAT(WhyOf([](SceneOptions& o) { o.rocks_per_ha = -1; }), StartsWith("rocks_per_ha:"));
}

TEST(SimSceneOptionsTest, BoundaryValuesPass) {
  EXPECT_EQ(WhyOf([](SceneOptions& o) { o.slope_deg = 30; }), "");
  EXPECT_EQ(WhyOf([](SceneOptions& o) { o.density_stems_per_ha = 0; }), "");
  EXPECT_EQ(WhyOf([](SceneOptions& o) { o.placement = "clustered"; }), "");
  EXPECT_EQ(WhyOf([](SceneOptions& o) { o.species = "conifer"; }), "");
  EXPECT_EQ(WhyOf([](SceneOptions& o) {
              o.micro_relief_m = 0;
              o.undulation_amplitude_m = 0;
              o.fork_fraction = 1;
            }),
            "");
}

}  // namespace
}  // namespace forestinv::config
