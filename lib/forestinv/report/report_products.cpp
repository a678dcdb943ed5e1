#include "forestinv/report/report_products.hpp"

#include <tbb/parallel_invoke.h>

#include "forestinv/core/error.hpp"
#include "forestinv/report/charts.hpp"
#include "forestinv/report/html_report.hpp"
#include "forestinv/report/plot_area.hpp"
#include "forestinv/report/stem_map.hpp"

namespace forestinv::report {

ReportProducts BuildReport(const ReportInputs& in, const config::ReportOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("report." + why);
  ReportProducts out;
  const PlotArea area =
      ResolvePlotArea(options.boundary_xy_m, in.coverage_m.empty() ? CoverageCorners(in.dem) : in.coverage_m);
  out.stats = ComputePlotStats(in.trees, area, options);
  tbb::parallel_invoke(
      [&] {
        out.stem_map_png =
            StemMapPng(in.trees, in.dem, in.hillshade, area.polygon_m, options.map_image_size_px);
      },
      [&] { out.dbh_histogram_png = DbhHistogramPng(out.stats); },
      [&] { out.height_dbh_png = HeightDbhScatterPng(in.trees); },
      [&] {
        out.trees_csv = TreesCsv(in.trees, options.csv_decimal_comma);
        out.trees_geojson = TreesGeoJson(in.trees, options.crs_name);
        out.plot_summary_csv = PlotSummaryCsv(out.stats, options.csv_decimal_comma);
        out.dbh_classes_csv = DbhClassesCsv(out.stats, options.csv_decimal_comma);
        out.summary_json = PlotSummaryJson(out.stats);
      });
  HtmlReportInput html;
  html.title = options.title;
  html.subtitle = in.subtitle;
  html.trees = in.trees;
  html.stats = out.stats;
  html.stem_map_png = out.stem_map_png;
  html.dbh_histogram_png = out.dbh_histogram_png;
  html.height_dbh_png = out.height_dbh_png;
  html.run_info = in.run_info;
  out.report_html = HtmlReport(html);
  return out;
}

}  // namespace forestinv::report
