#pragma once
// Every product of the report stage from one call, as text and bytes (the
// stage adapter writes them): trees.csv, trees.geojson, plot_summary.csv,
// dbh_classes.csv, summary.json, the three chart PNGs and report.html.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/config/report_options.hpp"
#include "forestinv/core/raster.hpp"
#include "forestinv/dem/hillshade.hpp"
#include "forestinv/report/plot_stats.hpp"
#include "forestinv/report/tree_table.hpp"

namespace forestinv::report {

struct ReportInputs {
  std::vector<TreeRow> trees;
  Raster dem;                     // may be empty (no DEM: the map has no relief)
  dem::HillshadeImage hillshade;  // dem::Hillshade(dem), or empty
  // Points whose convex hull is the plot when options.boundary_xy_m is
  // empty. Empty: the DEM's valid cells (CoverageCorners(dem)).
  std::vector<Eigen::Vector2d> coverage_m;
  std::string subtitle;  // report.html's line under the title
  // report.html's settings / timings / quality sections (HtmlReportInput::run_info).
  nlohmann::ordered_json run_info = nlohmann::ordered_json::object();
};

struct ReportProducts {
  PlotStats stats;
  std::string trees_csv, trees_geojson, plot_summary_csv, dbh_classes_csv;
  nlohmann::ordered_json summary_json;
  std::vector<uint8_t> stem_map_png, dbh_histogram_png, height_dbh_png;
  std::string report_html;
};

// Throws Error when options fail Check() or the hillshade does not match the
// DEM. The charts are drawn in parallel (TBB); the output does not depend on
// the thread count.
ReportProducts BuildReport(const ReportInputs& inputs, const config::ReportOptions& options);

}  // namespace forestinv::report
