// SegmentOptions (lib/forestinv/config/segment_options.hpp) is tested here,
// with the module that owns it, until the lead wires section "segment" in.
#include "forestinv/config/segment_options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

std::string Why(const SegmentOptions& o) {
  std::string why;
  return o.Check(&why) ? "" : why;
}

void ExpectRejected(const std::function<void(SegmentOptions&)>& spoil, const std::string& key) {
  SegmentOptions o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must be", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(SegmentOptionsTest, DefaultsPassAndTheBandHoldsBreastHeight) {
  const SegmentOptions o;
  EXPECT_EQ(Why(o), "");
  EXPECT_EQ(o.method, "auto");
  EXPECT_LT(o.trunk_min_height_m, 1.3);
  EXPECT_GT(o.trunk_max_height_m, 1.3);
  EXPECT_GE(o.trunk_min_height_m, o.ground_max_height_m);
}

TEST(SegmentOptionsTest, RejectsBadValuesNamingTheKey) {
  using F = std::function<void(SegmentOptions&)>;
  ExpectRejected(F([](auto& o) { o.method = "neural"; }), "method");
  ExpectRejected(F([](auto& o) { o.network_scan_stride = 0; }), "network_scan_stride");
  ExpectRejected(F([](auto& o) { o.fusion_voxel_m = 0; }), "fusion_voxel_m");
  ExpectRejected(F([](auto& o) { o.ground_cell_size_m = 0; }), "ground_cell_size_m");
  ExpectRejected(F([](auto& o) { o.ground_cell_size_m = NAN; }), "ground_cell_size_m");
  ExpectRejected(F([](auto& o) { o.ground_window_m = 0.1; }), "ground_window_m");
  ExpectRejected(F([](auto& o) { o.ground_seed_tolerance_m = 0; }), "ground_seed_tolerance_m");
  ExpectRejected(F([](auto& o) { o.ground_below_tolerance_m = -1; }), "ground_below_tolerance_m");
  ExpectRejected(F([](auto& o) { o.ground_max_height_m = INFINITY; }), "ground_max_height_m");
  ExpectRejected(F([](auto& o) { o.voxel_size_m = 0; }), "voxel_size_m");
  ExpectRejected(F([](auto& o) { o.pca_radius_m = 0.01; }), "pca_radius_m");
  ExpectRejected(F([](auto& o) { o.pca_radius_m = 1.0; }), "pca_radius_m");
  ExpectRejected(F([](auto& o) { o.pca_min_points = 2; }), "pca_min_points");
  ExpectRejected(F([](auto& o) { o.fine_scale_min_points = -1; }), "fine_scale_min_points");
  ExpectRejected(F([](auto& o) { o.trunk_min_height_m = 0.05; }), "trunk_min_height_m");
  ExpectRejected(F([](auto& o) { o.trunk_max_height_m = o.trunk_min_height_m; }), "trunk_max_height_m");
  ExpectRejected(F([](auto& o) { o.trunk_max_tilt_deg = 90; }), "trunk_max_tilt_deg");
  ExpectRejected(F([](auto& o) { o.trunk_max_scatter = 0.5; }), "trunk_max_scatter");
  ExpectRejected(F([](auto& o) { o.trunk_min_span_m = -1; }), "trunk_min_span_m");
  ExpectRejected(F([](auto& o) { o.trunk_min_points = 0; }), "trunk_min_points");
  ExpectRejected(F([](auto& o) { o.trunk_grow_tilt_deg = 10; }), "trunk_grow_tilt_deg");
  ExpectRejected(F([](auto& o) { o.trunk_grow_steps = -1; }), "trunk_grow_steps");
  ExpectRejected(F([](auto& o) { o.trunk_grow_above_m = NAN; }), "trunk_grow_above_m");
  ExpectRejected(F([](auto& o) { o.other_max_height_m = 0; }), "other_max_height_m");
  ExpectRejected(F([](auto& o) { o.other_max_scatter = -0.1; }), "other_max_scatter");
}

TEST(SegmentOptionsTest, JsonRoundTripAndUnknownKey) {
  SegmentOptions o;
  o.method = "geometric";
  o.trunk_max_height_m = 8;
  SegmentOptions back;
  FromJson(ToJson(o), "segment.", &back);
  EXPECT_EQ(back.method, "geometric");
  EXPECT_EQ(back.trunk_max_height_m, 8);
  EXPECT_EQ(ToJson(back), ToJson(o));
  try {
    FromJson(nlohmann::json{{"voxel_size", 0.1}}, "segment.", &back);
    FAIL() << "an unknown key was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("segment.voxel_size"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::config
