// Every product from one call: consistent with each other, the same on 1 and
// 2 threads, and valid (empty) for zero trees.
#include "forestinv/report/report_products.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "forestinv/core/error.hpp"
#include "forestinv/report/canvas.hpp"

namespace forestinv::report {
namespace {

size_t Lines(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

// A 40 × 40 m DEM (80 × 80 cells of 0.5 m, origin (0, 40)) and 30 trees on a
// 5 m grid inside it, every fifth flagged, one failed.
ReportInputs Inputs() {
  ReportInputs in;
  in.dem = Raster(80, 80, 0, 40, 0.5, 100.0f);
  in.hillshade.width = 80;
  in.hillshade.height = 80;
  in.hillshade.values.assign(80 * 80, 200);
  for (int i = 0; i < 30; ++i) {
    TreeRow r;
    r.tree_id = 30 - i;  // given in reverse order
    r.x_m = 5 + 5 * (i % 6);
    r.y_m = 5 + 5 * (i / 6);
    r.dbh_cm = 10 + i;
    r.height_m = 8 + 0.5 * i;
    r.basal_area_m2 = BasalAreaM2(r.dbh_cm);
    r.quality = i % 5 == 0 ? "partial_arc" : "ok";
    in.trees.push_back(r);
  }
  in.trees[7].dbh_cm = NAN;
  in.trees[7].quality = "no_convergence";
  in.run_info["Timings (s)"] = {{"report", 0.1}};
  return in;
}

TEST(ReportProductsTest, AllProductsAgree) {
  const ReportInputs in = Inputs();
  const ReportProducts p = BuildReport(in, config::ReportOptions{});
  // The plot is the DEM's coverage: 40 × 40 m.
  EXPECT_DOUBLE_EQ(p.stats.area.area_m2, 1600.0);
  EXPECT_EQ(p.stats.area.source, "convex_hull");
  EXPECT_EQ(p.stats.n_trees, 29);
  EXPECT_EQ(p.stats.n_failed, 1);
  EXPECT_NEAR(p.stats.stems_per_ha, 29 / 0.16, 1e-9);
  EXPECT_EQ(Lines(p.trees_csv), 31u);
  EXPECT_EQ(p.trees_csv.substr(p.trees_csv.find('\n') + 1, 2), "1,");  // ordered by tree_id
  EXPECT_EQ(nlohmann::json::parse(p.trees_geojson)["features"].size(), 30u);
  EXPECT_EQ(Lines(p.plot_summary_csv), 2u);
  EXPECT_EQ(Lines(p.dbh_classes_csv), 1 + p.stats.dbh_classes.size());
  EXPECT_EQ(p.summary_json["n_trees"], 29);
  EXPECT_EQ(DecodePng(p.stem_map_png).width, 1000);
  EXPECT_EQ(DecodePng(p.dbh_histogram_png).width, 640);
  EXPECT_EQ(DecodePng(p.height_dbh_png).height, 400);
  EXPECT_EQ(p.report_html.find("http"), std::string::npos);
  EXPECT_NE(p.report_html.find("<h2>Timings (s)</h2>"), std::string::npos);
}

TEST(ReportProductsTest, SameOnOneAndTwoThreads) {
  const ReportInputs in = Inputs();
  ReportProducts one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = BuildReport(in, config::ReportOptions{});
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = BuildReport(in, config::ReportOptions{});
  }
  EXPECT_EQ(one.report_html, two.report_html);
  EXPECT_EQ(one.stem_map_png, two.stem_map_png);
  EXPECT_EQ(one.trees_csv, two.trees_csv);
}

TEST(ReportProductsTest, OptionsReachTheProducts) {
  config::ReportOptions options;
  options.csv_decimal_comma = true;
  options.boundary_xy_m = {0, 0, 20, 0, 20, 20, 0, 20};  // 400 m², trees with x, y ≤ 20
  options.crs_name = "EPSG:32633";
  options.title = "Stand 12";
  const ReportProducts p = BuildReport(Inputs(), options);
  EXPECT_EQ(p.stats.area.source, "boundary");
  EXPECT_DOUBLE_EQ(p.stats.area.area_m2, 400.0);
  EXPECT_EQ(p.stats.n_outside_plot + p.stats.n_trees + p.stats.n_failed, 30);
  EXPECT_EQ(p.trees_csv.rfind("tree_id;x_m;", 0), 0u);
  EXPECT_NE(p.trees_geojson.find("EPSG:32633"), std::string::npos);
  EXPECT_NE(p.report_html.find("<h1>Stand 12</h1>"), std::string::npos);
  options.dbh_class_width_cm = -1;
  EXPECT_THROW(BuildReport(Inputs(), options), Error);
}

TEST(ReportProductsTest, ZeroTreesGiveValidEmptyProducts) {
  ReportInputs in = Inputs();
  in.trees.clear();
  const ReportProducts p = BuildReport(in, config::ReportOptions{});
  EXPECT_EQ(Lines(p.trees_csv), 1u);
  EXPECT_TRUE(nlohmann::json::parse(p.trees_geojson)["features"].empty());
  EXPECT_EQ(p.stats.stems_per_ha, 0.0);
  EXPECT_EQ(Lines(p.dbh_classes_csv), 1u);
  EXPECT_TRUE(p.summary_json["qmd_cm"].is_null());
  EXPECT_NO_THROW(DecodePng(p.stem_map_png));
  EXPECT_NO_THROW(DecodePng(p.dbh_histogram_png));
  EXPECT_NO_THROW(DecodePng(p.height_dbh_png));
  EXPECT_NE(p.report_html.find("</html>"), std::string::npos);
  // Nothing at all: no DEM, no trees.
  const ReportInputs no_inputs;
  const ReportProducts nothing = BuildReport(no_inputs, config::ReportOptions{});
  EXPECT_EQ(nothing.stats.area.source, "none");
  EXPECT_NO_THROW(DecodePng(nothing.stem_map_png));
}

}  // namespace
}  // namespace forestinv::report
