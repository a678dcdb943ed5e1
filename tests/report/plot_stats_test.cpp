// Stand figures of hand-made plots, each checked against the sums worked out
// in the comments.
#include "forestinv/report/plot_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::report {
namespace {

using V = Eigen::Vector2d;

TreeRow Tree(int id, double x, double y, double dbh_cm, double height_m, const std::string& quality = "ok") {
  TreeRow r;
  r.tree_id = id;
  r.x_m = x;
  r.y_m = y;
  r.dbh_cm = dbh_cm;
  r.height_m = height_m;
  r.basal_area_m2 = BasalAreaM2(dbh_cm);
  r.quality = quality;
  return r;
}

// A 50 × 20 m plot: 1000 m² = 0.1 ha.
PlotArea Plot() { return ResolvePlotArea({0, 0, 50, 0, 50, 20, 0, 20}, {}); }

// DBH 10, 20, 30, 40 cm with heights 10, 15, 20, 25 m.
std::vector<TreeRow> FourTrees() {
  return {Tree(1, 5, 5, 10, 10), Tree(2, 15, 5, 20, 15), Tree(3, 25, 15, 30, 20), Tree(4, 45, 10, 40, 25)};
}

// The figures of FourTrees() on Plot():
//   stems/ha = 4 / 0.1 = 40
//   Σd² = 100 + 400 + 900 + 1600 = 3000 cm², QMD = √(3000/4) = √750 = 27.3861 cm
//   Σg = π/4 · (0.01 + 0.04 + 0.09 + 0.16) m² = π/4 · 0.3 = 0.235619 m², BA/ha = 2.356194
//   mean height = (10 + 15 + 20 + 25)/4 = 17.5 m
//   Lorey = Σ g h / Σ g = (0.01·10 + 0.04·15 + 0.09·20 + 0.16·25) / 0.3 = 6.5 / 0.3 = 21.6667 m
void ExpectFourTreeFigures(const PlotStats& s) {
  EXPECT_EQ(s.n_trees, 4);
  EXPECT_NEAR(s.stems_per_ha, 40.0, 1e-9);
  EXPECT_NEAR(s.basal_area_m2_per_ha, 2.356194490192345, 1e-12);
  EXPECT_NEAR(s.qmd_cm, 27.386127875258307, 1e-12);
  EXPECT_NEAR(s.mean_dbh_cm, 25.0, 1e-12);
  EXPECT_EQ(s.min_dbh_cm, 10.0);
  EXPECT_EQ(s.max_dbh_cm, 40.0);
  EXPECT_NEAR(s.mean_height_m, 17.5, 1e-12);
  EXPECT_NEAR(s.lorey_height_m, 21.666666666666668, 1e-12);
  EXPECT_EQ(s.n_with_height, 4);
}

TEST(PlotStatsTest, FourTreesByHand) {
  const PlotStats s = ComputePlotStats(FourTrees(), Plot(), config::ReportOptions{});
  EXPECT_DOUBLE_EQ(s.area.area_m2, 1000.0);
  ExpectFourTreeFigures(s);
  // 5 cm classes from [10, 15) to [40, 45): seven, every other one empty.
  ASSERT_EQ(s.dbh_classes.size(), 7u);
  const int counts[] = {1, 0, 1, 0, 1, 0, 1};
  for (size_t k = 0; k < 7; ++k) {
    EXPECT_DOUBLE_EQ(s.dbh_classes[k].lower_cm, 10.0 + 5.0 * k);
    EXPECT_DOUBLE_EQ(s.dbh_classes[k].upper_cm, 15.0 + 5.0 * k);
    EXPECT_EQ(s.dbh_classes[k].count, counts[k]);
    EXPECT_NEAR(s.dbh_classes[k].stems_per_ha, 10.0 * counts[k], 1e-9);
  }
  // The 40 cm tree's class: π/4 · 0.16 m² / 0.1 ha = 1.256637 m²/ha.
  EXPECT_NEAR(s.dbh_classes[6].basal_area_m2_per_ha, 1.2566370614359172, 1e-12);
  double sum_ba = 0;
  for (const DbhClass& c : s.dbh_classes) sum_ba += c.basal_area_m2_per_ha;
  EXPECT_NEAR(sum_ba, s.basal_area_m2_per_ha, 1e-12);
}

TEST(PlotStatsTest, ExcludedTreesChangeNothingButTheirCounts) {
  std::vector<TreeRow> rows = FourTrees();
  rows.push_back(Tree(5, 10, 10, NAN, 12, "no_convergence"));  // no DBH: failed
  rows.push_back(Tree(6, 60, 10, 50, 30));                     // outside the 50 m plot
  rows.push_back(Tree(7, 20, 10, 5, 4));                       // below min_dbh_cm
  rows.push_back(Tree(8, 30, 10, 35, 22, "partial_arc"));      // flagged, left out by option
  rows.push_back(Tree(9, 30, 12, 35, 22, "failed"));           // failed by name
  config::ReportOptions options;
  options.min_dbh_cm = 7;
  options.count_flagged_trees = false;
  const PlotStats s = ComputePlotStats(rows, Plot(), options);
  ExpectFourTreeFigures(s);
  EXPECT_EQ(s.n_rows, 9);
  EXPECT_EQ(s.n_failed, 2);
  EXPECT_EQ(s.n_outside_plot, 1);
  EXPECT_EQ(s.n_below_min_dbh, 1);
  EXPECT_EQ(s.n_flagged_excluded, 1);
  EXPECT_EQ(s.n_flagged_counted, 0);
}

TEST(PlotStatsTest, FlaggedTreesCountByDefault) {
  // A flagged 15 cm tree without a height joins the four:
  //   stems/ha = 5 / 0.1 = 50; QMD = √((3000 + 225)/5) = √645 = 25.39685 cm;
  //   BA/ha = π/4 · (0.3 + 0.0225) / 0.1 = 2.532909;
  //   heights (mean, Lorey) from the four trees with one, unchanged.
  std::vector<TreeRow> rows = FourTrees();
  rows.push_back(Tree(5, 35, 5, 15, NAN, "poor_fit"));
  const PlotStats s = ComputePlotStats(rows, Plot(), config::ReportOptions{});
  EXPECT_EQ(s.n_trees, 5);
  EXPECT_EQ(s.n_flagged_counted, 1);
  EXPECT_NEAR(s.stems_per_ha, 50.0, 1e-9);
  EXPECT_NEAR(s.qmd_cm, 25.39685019840059, 1e-12);
  EXPECT_NEAR(s.basal_area_m2_per_ha, 3.14159265358979 / 4 * 0.3225 / 0.1, 1e-12);
  EXPECT_NEAR(s.mean_height_m, 17.5, 1e-12);
  EXPECT_NEAR(s.lorey_height_m, 21.666666666666668, 1e-12);
  EXPECT_EQ(s.n_with_height, 4);
  // The 15 cm tree opens the class [15, 20): a limit belongs to the class above.
  EXPECT_EQ(s.dbh_classes[1].lower_cm, 15.0);
  EXPECT_EQ(s.dbh_classes[1].count, 1);
}

TEST(PlotStatsTest, ClassWidthAndLimits) {
  // 2.5 cm classes; 7.5 is a limit, 7.49 is not.
  config::ReportOptions options;
  options.dbh_class_width_cm = 2.5;
  const PlotStats s = ComputePlotStats(
      {Tree(1, 1, 1, 7.49, 8), Tree(2, 2, 2, 7.5, 8), Tree(3, 3, 3, 12.4, 9)}, Plot(), options);
  // Classes [5, 7.5), [7.5, 10), [10, 12.5).
  ASSERT_EQ(s.dbh_classes.size(), 3u);
  EXPECT_DOUBLE_EQ(s.dbh_classes[0].lower_cm, 5.0);
  EXPECT_EQ(s.dbh_classes[0].count, 1);
  EXPECT_EQ(s.dbh_classes[1].count, 1);
  EXPECT_EQ(s.dbh_classes[2].count, 1);
  EXPECT_DOUBLE_EQ(s.dbh_classes[2].upper_cm, 12.5);
}

TEST(PlotStatsTest, NoTreesAndNoArea) {
  const PlotStats empty = ComputePlotStats({}, Plot(), config::ReportOptions{});
  EXPECT_EQ(empty.n_trees, 0);
  EXPECT_EQ(empty.stems_per_ha, 0.0);
  EXPECT_EQ(empty.basal_area_m2_per_ha, 0.0);
  EXPECT_TRUE(std::isnan(empty.qmd_cm));
  EXPECT_TRUE(std::isnan(empty.lorey_height_m));
  EXPECT_TRUE(empty.dbh_classes.empty());
  // No plot polygon: every tree counts, nothing is per hectare.
  const PlotStats no_area = ComputePlotStats(FourTrees(), ResolvePlotArea({}, {}), config::ReportOptions{});
  EXPECT_EQ(no_area.n_trees, 4);
  EXPECT_TRUE(std::isnan(no_area.stems_per_ha));
  EXPECT_NEAR(no_area.qmd_cm, 27.386127875258307, 1e-12);
  EXPECT_TRUE(std::isnan(no_area.dbh_classes[0].stems_per_ha));
}

TEST(PlotStatsTest, BadOptionsThrow) {
  config::ReportOptions options;
  options.dbh_class_width_cm = 0;
  EXPECT_THROW(ComputePlotStats(FourTrees(), Plot(), options), Error);
}

TEST(PlotStatsTest, SummaryCsvBytes) {
  const PlotStats s = ComputePlotStats(FourTrees(), Plot(), config::ReportOptions{});
  EXPECT_EQ(PlotSummaryCsv(s),
            "area_m2,area_source,n_trees,n_flagged_counted,n_failed,n_flagged_excluded,n_below_min_dbh,"
            "n_outside_plot,stems_per_ha,basal_area_m2_per_ha,qmd_cm,mean_dbh_cm,min_dbh_cm,max_dbh_cm,"
            "mean_height_m,lorey_height_m,n_with_height\n"
            "1000.0,boundary,4,0,0,0,0,0,40.0,2.36,27.39,25.00,10.00,40.00,17.50,21.67,4\n");
  const std::string classes = DbhClassesCsv(s, true);
  EXPECT_EQ(classes.substr(0, classes.find('\n', classes.find('\n') + 1) + 1),
            "class_lower_cm;class_upper_cm;count;stems_per_ha;basal_area_m2_per_ha\n"
            "10,0;15,0;1;10,0;0,079\n");  // π/4 · 0.1² m² / 0.1 ha = 0.0785 m²/ha
  const PlotStats empty = ComputePlotStats({}, ResolvePlotArea({}, {}), config::ReportOptions{});
  EXPECT_EQ(PlotSummaryCsv(empty).substr(PlotSummaryCsv(empty).find('\n') + 1),
            "0.0,none,0,0,0,0,0,0,,,,,,,,,0\n");
}

TEST(PlotStatsTest, SummaryJson) {
  const PlotStats s = ComputePlotStats(FourTrees(), Plot(), config::ReportOptions{});
  const nlohmann::ordered_json j = PlotSummaryJson(s);
  EXPECT_EQ(j["n_trees"], 4);
  EXPECT_NEAR(j["qmd_cm"].get<double>(), 27.386127875258307, 1e-12);
  EXPECT_EQ(j["area_source"], "boundary");
  EXPECT_EQ(j["plot_polygon_m"].size(), 4u);
  EXPECT_EQ(j["dbh_classes"].size(), 7u);
  EXPECT_EQ(j["dbh_classes"][6]["count"], 1);
  const nlohmann::ordered_json e = PlotSummaryJson(ComputePlotStats({}, ResolvePlotArea({}, {}), {}));
  EXPECT_TRUE(e["qmd_cm"].is_null());
  EXPECT_TRUE(e["stems_per_ha"].is_null());
  EXPECT_TRUE(e["dbh_classes"].is_array());
  EXPECT_NO_THROW(nlohmann::json::parse(e.dump()));
}

}  // namespace
}  // namespace forestinv::report
