// DemOptions lives in config/, but its tests sit with the DEM module's.
#include "forestinv/config/dem_options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/config/config.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

std::string Why(const DemOptions& o) {
  std::string why;
  return o.Check(&why) ? "" : why;
}

void ExpectRejected(const std::function<void(DemOptions&)>& spoil, const std::string& key) {
  DemOptions o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must be", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(DemOptionsTest, DefaultsPassAndFollowThePaper) {
  EXPECT_EQ(Why(DemOptions{}), "");
  EXPECT_EQ(DemOptions{}.cell_size_m, 0.5);
}

TEST(DemOptionsTest, RejectsBadValuesNamingTheKey) {
  using F = std::function<void(DemOptions&)>;
  ExpectRejected(F([](auto& o) { o.cell_size_m = 0; }), "cell_size_m");
  ExpectRejected(F([](auto& o) { o.cell_size_m = NAN; }), "cell_size_m");
  ExpectRejected(F([](auto& o) { o.cell_size_m = INFINITY; }), "cell_size_m");
  ExpectRejected(F([](auto& o) { o.thin_cell_m = -0.1; }), "thin_cell_m");
  ExpectRejected(F([](auto& o) { o.neighbour_radius_m = 0; }), "neighbour_radius_m");
  ExpectRejected(F([](auto& o) { o.neighbour_radius_m = 0.05; }), "neighbour_radius_m");
  ExpectRejected(F([](auto& o) { o.slope_radius_m = 0.4; }), "slope_radius_m");
  ExpectRejected(F([](auto& o) { o.max_above_neighbours_m = 0; }), "max_above_neighbours_m");
  ExpectRejected(F([](auto& o) { o.max_below_neighbours_m = NAN; }), "max_below_neighbours_m");
  ExpectRejected(F([](auto& o) { o.min_neighbours = 2; }), "min_neighbours");
  ExpectRejected(F([](auto& o) { o.max_tin_edge_m = 0; }), "max_tin_edge_m");
  ExpectRejected(F([](auto& o) { o.max_extrapolation_m = -1; }), "max_extrapolation_m");
  ExpectRejected(F([](auto& o) { o.max_distance_to_ground_m = 0; }), "max_distance_to_ground_m");
  ExpectRejected(F([](auto& o) { o.hillshade_azimuth_deg = 400; }), "hillshade_azimuth_deg");
  ExpectRejected(F([](auto& o) { o.hillshade_altitude_deg = 0; }), "hillshade_altitude_deg");
}

TEST(DemOptionsTest, ConfigSectionIsDemAndErrorsNameTheFullKey) {
  const Config defaults;
  EXPECT_TRUE(defaults.ToJson().contains("dem"));
  EXPECT_EQ(defaults.ToJson()["dem"]["cell_size_m"], 0.5);
  nlohmann::json j = {{"dem", {{"cell_size_m", 0.25}}}};
  EXPECT_EQ(Config::FromJson(j).dem.cell_size_m, 0.25);
  j["dem"]["cell_size_m"] = 0;
  EXPECT_THAT([&] { Config::FromJson(j); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("dem.cell_size_m: must be > 0")));
  j = {{"dem", {{"cel_size_m", 0.25}}}};
  EXPECT_THAT([&] { Config::FromJson(j); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("dem.cel_size_m: unknown key")));
}

}  // namespace
}  // namespace forestinv::config
