// FitDbhOptions: defaults pass, every bad value is rejected naming its key,
// and through Config the message carries the section ("fit_dbh.<key>").
#include "forestinv/config/fit_dbh_options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/config/config.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

using ::testing::HasSubstr;

std::string Why(const FitDbhOptions& o) {
  std::string why;
  return o.Check(&why) ? "" : why;
}

void ExpectRejected(const std::function<void(FitDbhOptions&)>& spoil, const std::string& key) {
  FitDbhOptions o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(FitDbhOptionsTest, DefaultsPassAndFollowThePaper) {
  const FitDbhOptions o;
  EXPECT_EQ(Why(o), "");
  EXPECT_EQ(o.breast_height_m, 1.3);
  // The DBH slices lie within the axis slices' span, so the axis is measured where the DBH is.
  for (double off : o.slice_offsets_m) {
    EXPECT_GE(o.breast_height_m + off, o.axis_min_height_m);
    EXPECT_LE(o.breast_height_m + off, o.axis_max_height_m);
  }
}

TEST(FitDbhOptionsTest, RejectsBadValuesNamingTheKey) {
  using F = std::function<void(FitDbhOptions&)>;
  ExpectRejected(F([](auto& o) { o.breast_height_m = 0; }), "breast_height_m");
  ExpectRejected(F([](auto& o) { o.breast_height_m = NAN; }), "breast_height_m");
  ExpectRejected(F([](auto& o) { o.breast_height_m = INFINITY; }), "breast_height_m");
  ExpectRejected(F([](auto& o) { o.slice_thickness_m = -0.1; }), "slice_thickness_m");
  ExpectRejected(F([](auto& o) { o.slice_offsets_m.clear(); }), "slice_offsets_m");
  ExpectRejected(F([](auto& o) { o.slice_offsets_m = {0, NAN}; }), "slice_offsets_m");
  ExpectRejected(F([](auto& o) { o.slice_offsets_m = {-1.5, 0}; }), "slice_offsets_m");
  ExpectRejected(F([](auto& o) { o.axis_min_height_m = -1; }), "axis_min_height_m");
  ExpectRejected(F([](auto& o) { o.axis_max_height_m = o.axis_min_height_m; }), "axis_max_height_m");
  ExpectRejected(F([](auto& o) { o.axis_step_m = 0; }), "axis_step_m");
  ExpectRejected(F([](auto& o) { o.axis_step_m = 10; }), "axis_step_m");
  ExpectRejected(F([](auto& o) { o.max_lean_deg = 90; }), "max_lean_deg");
  ExpectRejected(F([](auto& o) { o.ransac_iterations = 0; }), "ransac_iterations");
  ExpectRejected(F([](auto& o) { o.ransac_confidence = 1; }), "ransac_confidence");
  ExpectRejected(F([](auto& o) { o.ransac_threshold_m = 0; }), "ransac_threshold_m");
  ExpectRejected(F([](auto& o) { o.robust_loss = "tukey"; }), "robust_loss");
  ExpectRejected(F([](auto& o) { o.robust_loss_scale_m = 0; }), "robust_loss_scale_m");
  ExpectRejected(F([](auto& o) { o.max_solver_iterations = 0; }), "max_solver_iterations");
  ExpectRejected(F([](auto& o) { o.min_radius_m = 0; }), "min_radius_m");
  ExpectRejected(F([](auto& o) { o.max_radius_m = o.min_radius_m; }), "max_radius_m");
  ExpectRejected(F([](auto& o) { o.min_points = 2; }), "min_points");
  ExpectRejected(F([](auto& o) { o.min_arc_coverage_deg = 400; }), "min_arc_coverage_deg");
  ExpectRejected(F([](auto& o) { o.max_taper_residual_m = 0; }), "max_taper_residual_m");
  ExpectRejected(F([](auto& o) { o.max_taper_slope = -1; }), "max_taper_slope");
  ExpectRejected(F([](auto& o) { o.min_slices = 0; }), "min_slices");
  ExpectRejected(F([](auto& o) { o.min_slices = 6; }), "min_slices");
  ExpectRejected(F([](auto& o) { o.max_rmse_m = 0; }), "max_rmse_m");
  ExpectRejected(F([](auto& o) { o.noise_model = "gaussian"; }), "noise_model");
  ExpectRejected(F([](auto& o) { o.ellipse_prior_fraction = 0; }), "ellipse_prior_fraction");
  ExpectRejected(F([](auto& o) { o.crown_radius_m = 0; }), "crown_radius_m");
  ExpectRejected(F([](auto& o) { o.height_percentile = 0; }), "height_percentile");
  ExpectRejected(F([](auto& o) { o.height_percentile = 101; }), "height_percentile");
}

TEST(FitDbhOptionsTest, ConfigErrorsNameTheSectionAndKey) {
  try {
    Config::FromJson({{"fit_dbh", {{"breast_height_m", 0}}}});
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fit_dbh.breast_height_m: must be > 0"));
  }
  try {
    Config::FromJson({{"fit_dbh", {{"breast_hieght_m", 1.3}}}});
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("fit_dbh.breast_hieght_m: unknown key"));
  }
}

TEST(FitDbhOptionsTest, RoundTripsAndOverridesThroughConfig) {
  const Config c = ResolveConfig(
      "", {"fit_dbh.slice_offsets_m=[-0.1,0,0.1]", "fit_dbh.robust_loss=cauchy", "fit_dbh.min_slices=2"});
  EXPECT_EQ(c.fit_dbh.slice_offsets_m, (std::vector<double>{-0.1, 0, 0.1}));
  EXPECT_EQ(c.fit_dbh.robust_loss, "cauchy");
  EXPECT_EQ(c.fit_dbh.min_slices, 2);
  const Config back = Config::FromJson(c.ToJson());
  EXPECT_EQ(back.fit_dbh.slice_offsets_m, c.fit_dbh.slice_offsets_m);
  EXPECT_EQ(back.fit_dbh.breast_height_m, 1.3);
}

}  // namespace
}  // namespace forestinv::config
