#include "forestinv/report/plot_stats.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/report/csv_text.hpp"

namespace forestinv::report {

namespace {

constexpr double kM2PerHa = 1e4;

// Class index of a DBH: floor(d / w), nudged so that a DBH on a class limit
// (15.0 with 5 cm classes, 0.3 with 0.1 cm ones) lands in the class it opens
// despite the rounding of d / w.
int ClassIndex(double dbh_cm, double width_cm) {
  return static_cast<int>(std::floor(dbh_cm / width_cm * (1 + 1e-12)));
}

nlohmann::ordered_json Number(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

}  // namespace

PlotStats ComputePlotStats(const std::vector<TreeRow>& rows, const PlotArea& area,
                           const config::ReportOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("report." + why);
  PlotStats s;
  s.area = area;
  s.n_rows = static_cast<int>(rows.size());
  s.dbh_class_width_cm = options.dbh_class_width_cm;
  const bool has_polygon = area.polygon_m.size() >= 3;
  std::vector<const TreeRow*> counted;
  for (const TreeRow& r : rows) {
    const TreeQuality q = ClassifyTree(r);
    if (q == TreeQuality::kFailed) {
      ++s.n_failed;
    } else if (q == TreeQuality::kFlagged && !options.count_flagged_trees) {
      ++s.n_flagged_excluded;
    } else if (r.dbh_cm < options.min_dbh_cm) {
      ++s.n_below_min_dbh;
    } else if (has_polygon && !InsidePolygon(area.polygon_m, Eigen::Vector2d(r.x_m, r.y_m))) {
      ++s.n_outside_plot;
    } else {
      counted.push_back(&r);
      if (q == TreeQuality::kFlagged) ++s.n_flagged_counted;
    }
  }
  s.n_trees = static_cast<int>(counted.size());
  const double area_ha = area.area_m2 / kM2PerHa;
  const bool per_ha = area_ha > 0;
  double sum_d = 0, sum_d2 = 0, sum_g = 0, sum_h = 0, sum_gh = 0, sum_g_with_height = 0;
  for (const TreeRow* r : counted) {
    const double g = BasalAreaM2(r->dbh_cm);
    sum_d += r->dbh_cm;
    sum_d2 += r->dbh_cm * r->dbh_cm;
    sum_g += g;
    s.min_dbh_cm = std::isnan(s.min_dbh_cm) ? r->dbh_cm : std::min(s.min_dbh_cm, r->dbh_cm);
    s.max_dbh_cm = std::isnan(s.max_dbh_cm) ? r->dbh_cm : std::max(s.max_dbh_cm, r->dbh_cm);
    if (std::isfinite(r->height_m)) {
      ++s.n_with_height;
      sum_h += r->height_m;
      sum_gh += g * r->height_m;
      sum_g_with_height += g;
    }
  }
  if (per_ha) {
    s.stems_per_ha = s.n_trees / area_ha;
    s.basal_area_m2_per_ha = sum_g / area_ha;
  }
  if (s.n_trees > 0) {
    s.qmd_cm = std::sqrt(sum_d2 / s.n_trees);
    s.mean_dbh_cm = sum_d / s.n_trees;
  }
  if (s.n_with_height > 0) {
    s.mean_height_m = sum_h / s.n_with_height;
    s.lorey_height_m = sum_gh / sum_g_with_height;
  }
  if (s.n_trees > 0) {
    const int first = ClassIndex(s.min_dbh_cm, options.dbh_class_width_cm);
    const int last = ClassIndex(s.max_dbh_cm, options.dbh_class_width_cm);
    s.dbh_classes.resize(static_cast<size_t>(last - first + 1));
    for (int k = first; k <= last; ++k) {
      DbhClass& c = s.dbh_classes[static_cast<size_t>(k - first)];
      c.lower_cm = k * options.dbh_class_width_cm;
      c.upper_cm = (k + 1) * options.dbh_class_width_cm;
    }
    for (const TreeRow* r : counted) {
      DbhClass& c =
          s.dbh_classes[static_cast<size_t>(ClassIndex(r->dbh_cm, options.dbh_class_width_cm) - first)];
      ++c.count;
      c.basal_area_m2_per_ha += BasalAreaM2(r->dbh_cm);
    }
    for (DbhClass& c : s.dbh_classes) {
      c.stems_per_ha = per_ha ? c.count / area_ha : PlotStats::kNaN;
      c.basal_area_m2_per_ha = per_ha ? c.basal_area_m2_per_ha / area_ha : PlotStats::kNaN;
    }
  }
  return s;
}

std::string PlotSummaryCsv(const PlotStats& s, bool decimal_comma) {
  CsvText csv({"area_m2", "area_source", "n_trees", "n_flagged_counted", "n_failed", "n_flagged_excluded",
               "n_below_min_dbh", "n_outside_plot", "stems_per_ha", "basal_area_m2_per_ha", "qmd_cm",
               "mean_dbh_cm", "min_dbh_cm", "max_dbh_cm", "mean_height_m", "lorey_height_m", "n_with_height"},
              decimal_comma);
  csv.Add(s.area.area_m2, 1)
      .Add(s.area.source)
      .Add(s.n_trees)
      .Add(s.n_flagged_counted)
      .Add(s.n_failed)
      .Add(s.n_flagged_excluded)
      .Add(s.n_below_min_dbh)
      .Add(s.n_outside_plot)
      .Add(s.stems_per_ha, 1)
      .Add(s.basal_area_m2_per_ha, 2)
      .Add(s.qmd_cm, 2)
      .Add(s.mean_dbh_cm, 2)
      .Add(s.min_dbh_cm, 2)
      .Add(s.max_dbh_cm, 2)
      .Add(s.mean_height_m, 2)
      .Add(s.lorey_height_m, 2)
      .Add(s.n_with_height);
  csv.EndRow();
  return csv.Text();
}

std::string DbhClassesCsv(const PlotStats& s, bool decimal_comma) {
  CsvText csv({"class_lower_cm", "class_upper_cm", "count", "stems_per_ha", "basal_area_m2_per_ha"},
              decimal_comma);
  for (const DbhClass& c : s.dbh_classes) {
    csv.Add(c.lower_cm, 1)
        .Add(c.upper_cm, 1)
        .Add(c.count)
        .Add(c.stems_per_ha, 1)
        .Add(c.basal_area_m2_per_ha, 3);
    csv.EndRow();
  }
  return csv.Text();
}

nlohmann::ordered_json PlotSummaryJson(const PlotStats& s) {
  nlohmann::ordered_json j;
  j["area_m2"] = Number(s.area.area_m2);
  j["area_source"] = s.area.source;
  nlohmann::ordered_json polygon = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& p : s.area.polygon_m) polygon.push_back({p.x(), p.y()});
  j["plot_polygon_m"] = std::move(polygon);
  j["n_rows"] = s.n_rows;
  j["n_trees"] = s.n_trees;
  j["n_flagged_counted"] = s.n_flagged_counted;
  j["n_failed"] = s.n_failed;
  j["n_flagged_excluded"] = s.n_flagged_excluded;
  j["n_below_min_dbh"] = s.n_below_min_dbh;
  j["n_outside_plot"] = s.n_outside_plot;
  j["n_with_height"] = s.n_with_height;
  j["stems_per_ha"] = Number(s.stems_per_ha);
  j["basal_area_m2_per_ha"] = Number(s.basal_area_m2_per_ha);
  j["qmd_cm"] = Number(s.qmd_cm);
  j["mean_dbh_cm"] = Number(s.mean_dbh_cm);
  j["min_dbh_cm"] = Number(s.min_dbh_cm);
  j["max_dbh_cm"] = Number(s.max_dbh_cm);
  j["mean_height_m"] = Number(s.mean_height_m);
  j["lorey_height_m"] = Number(s.lorey_height_m);
  j["dbh_class_width_cm"] = s.dbh_class_width_cm;
  nlohmann::ordered_json classes = nlohmann::ordered_json::array();
  for (const DbhClass& c : s.dbh_classes) {
    classes.push_back({{"class_lower_cm", c.lower_cm},
                       {"class_upper_cm", c.upper_cm},
                       {"count", c.count},
                       {"stems_per_ha", Number(c.stems_per_ha)},
                       {"basal_area_m2_per_ha", Number(c.basal_area_m2_per_ha)}});
  }
  j["dbh_classes"] = std::move(classes);
  return j;
}

}  // namespace forestinv::report
