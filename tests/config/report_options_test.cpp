// ReportOptions: defaults pass, bad values are named, JSON round trip with the
// strict key check of option_visitor.hpp.
#include "forestinv/config/report_options.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {
namespace {

std::string Why(const ReportOptions& o) {
  std::string why;
  return o.Check(&why) ? "" : why;
}

void ExpectRejected(const std::function<void(ReportOptions&)>& spoil, const std::string& key) {
  ReportOptions o;
  spoil(o);
  const std::string why = Why(o);
  EXPECT_EQ(why.rfind(key + ": must be", 0), 0u) << "key " << key << ", got \"" << why << "\"";
}

TEST(ReportOptionsTest, DefaultsPass) {
  const ReportOptions o;
  EXPECT_EQ(Why(o), "");
  EXPECT_EQ(o.dbh_class_width_cm, 5.0);
  EXPECT_TRUE(o.boundary_xy_m.empty());
  EXPECT_FALSE(o.csv_decimal_comma);
  EXPECT_FALSE(o.write_tree_clouds);
}

TEST(ReportOptionsTest, RejectsBadValuesNamingTheKey) {
  using F = std::function<void(ReportOptions&)>;
  ExpectRejected(F([](auto& o) { o.dbh_class_width_cm = 0; }), "dbh_class_width_cm");
  ExpectRejected(F([](auto& o) { o.dbh_class_width_cm = NAN; }), "dbh_class_width_cm");
  ExpectRejected(F([](auto& o) { o.dbh_class_width_cm = INFINITY; }), "dbh_class_width_cm");
  ExpectRejected(F([](auto& o) { o.min_dbh_cm = -1; }), "min_dbh_cm");
  ExpectRejected(F([](auto& o) { o.boundary_xy_m = {0, 0, 1, 0, 1}; }), "boundary_xy_m");
  ExpectRejected(F([](auto& o) { o.boundary_xy_m = {0, 0, 1, 0}; }), "boundary_xy_m");
  ExpectRejected(F([](auto& o) { o.boundary_xy_m = {0, 0, 1, 1, 2, 2}; }), "boundary_xy_m");  // collinear
  ExpectRejected(F([](auto& o) { o.boundary_xy_m = {0, 0, 1, 0, NAN, 1}; }), "boundary_xy_m");
  ExpectRejected(F([](auto& o) { o.map_image_size_px = 99; }), "map_image_size_px");
  ReportOptions triangle;
  triangle.boundary_xy_m = {0, 0, 10, 0, 0, 10};
  EXPECT_EQ(Why(triangle), "");
}

TEST(ReportOptionsTest, JsonRoundTripAndStrictKeys) {
  ReportOptions o;
  o.boundary_xy_m = {0, 0, 30, 0, 30, 30};
  o.csv_decimal_comma = true;
  o.crs_name = "EPSG:25832";
  ReportOptions back;
  FromJson(ToJson(o), "report.", &back);
  EXPECT_EQ(back.boundary_xy_m, o.boundary_xy_m);
  EXPECT_TRUE(back.csv_decimal_comma);
  EXPECT_EQ(back.crs_name, "EPSG:25832");
  try {
    FromJson(nlohmann::json{{"dbh_class_widht_cm", 2}}, "report.", &back);
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "report.dbh_class_widht_cm: unknown key");
  }
  EXPECT_THROW(FromJson(nlohmann::json{{"boundary_xy_m", {{0, 0}, {1, 0}, {0, 1}}}}, "report.", &back),
               Error);
  EXPECT_THROW(FromJson(nlohmann::json{{"csv_decimal_comma", 1}}, "report.", &back), Error);
  EXPECT_THROW(FromJson(nlohmann::json{{"dbh_class_width_cm", -2}}, "report.", &back), Error);
  EXPECT_EQ(KeyHelp<ReportOptions>("report.").size(), 9u);
}

}  // namespace
}  // namespace forestinv::config
