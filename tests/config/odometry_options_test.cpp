// OdometryOptions: the defaults pass Check(), bad values are named, JSON keys
// are strict (config/option_visitor.hpp).
#include "forestinv/config/odometry_options.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

TEST(OdometryOptions, DefaultsAreValid) {
  std::string why;
  EXPECT_TRUE(OdometryOptions().Check(&why)) << why;
}

TEST(OdometryOptions, BadValuesAreNamed) {
  auto rejects = [](auto edit, const std::string& key) {
    OdometryOptions o;
    edit(o);
    std::string why;
    EXPECT_FALSE(o.Check(&why)) << key;
    EXPECT_EQ(why.rfind(key + ":", 0), 0u) << why;
  };
  rejects([](OdometryOptions& o) { o.scan_voxel_m = 0; }, "scan_voxel_m");
  rejects([](OdometryOptions& o) { o.plane_neighbours = 2; }, "plane_neighbours");
  rejects([](OdometryOptions& o) { o.output_keep = "last"; }, "output_keep");
  rejects([](OdometryOptions& o) { o.max_range_m = o.min_range_m; }, "max_range_m");
  rejects([](OdometryOptions& o) { o.point_noise_m = std::nan(""); }, "point_noise_m");
  rejects([](OdometryOptions& o) { o.max_iterations = 0; }, "max_iterations");
  rejects([](OdometryOptions& o) { o.keyframe_angle_deg = 200; }, "keyframe_angle_deg");
}

TEST(OdometryOptions, JsonRoundTripAndUnknownKeys) {
  OdometryOptions o;
  o.map_voxel_m = 0.3;
  OdometryOptions back;
  FromJson(ToJson(o), "odometry.", &back);
  EXPECT_EQ(back.map_voxel_m, 0.3);
  EXPECT_THROW(FromJson(nlohmann::json{{"map_voxel", 0.3}}, "odometry.", &back), Error);
  EXPECT_EQ(KeyHelp<OdometryOptions>("odometry.").size(), ToJson(o).size());
}

}  // namespace
}  // namespace forestinv::config
