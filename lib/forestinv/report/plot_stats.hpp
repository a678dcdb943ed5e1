#pragma once
// Stand figures of one plot from its tree table: stems and basal area per
// hectare, quadratic mean diameter, mean and Lorey's height, and the DBH class
// table; as plot_summary.csv, dbh_classes.csv and summary.json.
//
// Which trees count: a tree counts when it has a valid DBH and is not failed
// (ClassifyTree ≠ kFailed), its DBH is at least min_dbh_cm, it stands inside
// the plot polygon (edge included; every tree counts when the area has no
// polygon), and, when count_flagged_trees is off, its quality is "ok". Heights enter only from counted trees
// with a finite height.
//
// With n counted trees of DBH d_i (cm), basal area g_i = π/4·(d_i/100)² (m²)
// and height h_i, on A m² (A/10⁴ ha):
//   stems/ha = n / (A/10⁴)             BA/ha = Σ g_i / (A/10⁴)  (m²/ha)
//   QMD = √(Σ d_i² / n)  (cm)          mean height = Σ h_i / n_h
//   Lorey's height = Σ g_i h_i / Σ g_i  (over trees with a height)
// The QMD is the diameter of the tree of mean basal area; Lorey's height
// weights each tree by its basal area, so it is not pulled down by many thin
// understorey stems (West, Tree and Forest Measurement, 2009, ch. 6–7).
// Per-hectare figures are NaN for a zero area, means NaN without trees.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/config/report_options.hpp"
#include "forestinv/report/plot_area.hpp"
#include "forestinv/report/tree_table.hpp"

namespace forestinv::report {

// DBH class [lower_cm, upper_cm).
struct DbhClass {
  double lower_cm = 0, upper_cm = 0;
  int count = 0;
  double stems_per_ha = 0;
  double basal_area_m2_per_ha = 0;
};

struct PlotStats {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  PlotArea area;
  // Rows given, and why the others did not count (each row in one group, in
  // this order of tests).
  int n_rows = 0;
  int n_failed = 0;            // no valid DBH, or quality "failed"
  int n_flagged_excluded = 0;  // flagged while count_flagged_trees is off
  int n_below_min_dbh = 0;
  int n_outside_plot = 0;
  int n_trees = 0;            // counted
  int n_flagged_counted = 0;  // of n_trees, flagged ones
  int n_with_height = 0;      // of n_trees, with a finite height
  double stems_per_ha = kNaN;
  double basal_area_m2_per_ha = kNaN;
  double qmd_cm = kNaN;
  double mean_dbh_cm = kNaN;
  double min_dbh_cm = kNaN, max_dbh_cm = kNaN;
  double mean_height_m = kNaN;
  double lorey_height_m = kNaN;
  double dbh_class_width_cm = 0;
  // Every class from the thinnest counted tree's to the thickest's, empty ones
  // between included; none without trees.
  std::vector<DbhClass> dbh_classes;
};

// Uses options.dbh_class_width_cm, min_dbh_cm and count_flagged_trees (the
// plot area is resolved by the caller, ResolvePlotArea). Throws Error when
// options fail Check().
PlotStats ComputePlotStats(const std::vector<TreeRow>& rows, const PlotArea& area,
                           const config::ReportOptions& options);

// plot_summary.csv: one header row and one value row (plots of a batch
// concatenate): area_m2, area_source, n_trees, n_flagged_counted, n_failed,
// n_flagged_excluded, n_below_min_dbh, n_outside_plot, stems_per_ha,
// basal_area_m2_per_ha, qmd_cm, mean_dbh_cm, min_dbh_cm, max_dbh_cm,
// mean_height_m, lorey_height_m, n_with_height.
std::string PlotSummaryCsv(const PlotStats& stats, bool decimal_comma = false);
// dbh_classes.csv: class_lower_cm, class_upper_cm, count, stems_per_ha,
// basal_area_m2_per_ha, one row per class.
std::string DbhClassesCsv(const PlotStats& stats, bool decimal_comma = false);
// summary.json: every figure of PlotStats under the names of the CSV columns
// (null when not a number), "plot_polygon_m" as [[x, y], ...] and
// "dbh_classes" as an array of objects.
nlohmann::ordered_json PlotSummaryJson(const PlotStats& stats);

}  // namespace forestinv::report
