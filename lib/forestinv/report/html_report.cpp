#include "forestinv/report/html_report.hpp"

#include <fmt/format.h>

#include <map>

#include "forestinv/report/base64.hpp"
#include "forestinv/report/csv_text.hpp"

namespace forestinv::report {

namespace {

constexpr char kStyle[] =
    R"(body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Arial,sans-serif;margin:2em auto;
max-width:1100px;padding:0 1em;color:#212121;line-height:1.4}
h1{margin-bottom:0.1em}h2{margin-top:1.6em;border-bottom:1px solid #ccc;padding-bottom:0.2em}
.sub{color:#666;margin-top:0}
.figures{display:flex;flex-wrap:wrap;gap:0.8em;margin:1em 0}
.figure{border:1px solid #ddd;border-radius:6px;padding:0.6em 1em;min-width:9em;background:#fafafa}
.figure .v{font-size:1.6em;font-weight:600}.figure .l{color:#555;font-size:0.9em}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.92em}
th,td{border:1px solid #ddd;padding:0.25em 0.6em;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums}
img{max-width:100%;height:auto;border:1px solid #ddd}
.note{color:#555;font-size:0.9em}
.ok{color:#1b7837}.flagged{color:#e67800}.failed{color:#c81e1e}
)";

std::string Num(double value, int decimals) {
  const std::string s = FormatFixed(value, decimals, false);
  return s.empty() ? "&ndash;" : s;
}

void Figure(std::string* html, const std::string& value, const std::string& label) {
  *html += "<div class=\"figure\"><div class=\"v\">" + value + "</div><div class=\"l\">" + label +
           "</div></div>\n";
}

void Image(std::string* html, const std::vector<uint8_t>& png, const std::string& alt) {
  if (png.empty()) return;
  *html += "<p><img src=\"" + DataUri("image/png", png) + "\" alt=\"" + HtmlEscape(alt) + "\"></p>\n";
}

// JSON values as table cells: strings as they are, numbers and the rest as JSON.
std::string CellText(const nlohmann::ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    // Shortest text that reads back the same (nlohmann's), not 17 digits.
    return v.dump();
  }
  return v.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

// Nested objects to rows of dotted keys.
void Flatten(const nlohmann::ordered_json& v, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>* rows) {
  if (v.is_object() && !v.empty()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), rows);
    }
    return;
  }
  rows->emplace_back(prefix, CellText(v));
}

void Headline(std::string* html, const PlotStats& s) {
  *html += "<div class=\"figures\">\n";
  Figure(html, std::to_string(s.n_trees), fmt::format("trees counted (of {} detected)", s.n_rows));
  Figure(html, Num(s.stems_per_ha, 0), "stems / ha");
  Figure(html, Num(s.basal_area_m2_per_ha, 1), "basal area m&sup2; / ha");
  Figure(html, Num(s.qmd_cm, 1), "quadratic mean DBH (cm)");
  Figure(html, Num(s.lorey_height_m, 1), "Lorey&rsquo;s height (m)");
  Figure(html, Num(s.mean_height_m, 1), "mean height (m)");
  Figure(html, Num(s.area.area_m2 / 1e4, 3), "plot area (ha, " + HtmlEscape(s.area.source) + ")");
  *html += "</div>\n";
  *html += fmt::format(
      "<p class=\"note\">Counted: trees with a valid DBH that are not failed{}, inside the plot. Not "
      "counted: {} "
      "failed, {} flagged (excluded by setting), {} below the minimum DBH, {} outside the plot. {} of the "
      "counted "
      "trees are flagged; {} have a height. Plot area {} m&sup2; ({}).</p>\n",
      s.n_flagged_excluded > 0 ? " or flagged" : "", s.n_failed, s.n_flagged_excluded, s.n_below_min_dbh,
      s.n_outside_plot, s.n_flagged_counted, s.n_with_height, Num(s.area.area_m2, 1),
      s.area.source == "boundary"      ? "configured boundary"
      : s.area.source == "convex_hull" ? "convex hull of the ground coverage"
                                       : "no coverage");
}

void FlaggedTable(std::string* html, const std::vector<TreeRow>& trees) {
  std::string rows;
  int n = 0;
  for (const TreeRow& r : SortedByTreeId(trees)) {
    const TreeQuality q = ClassifyTree(r);
    if (q == TreeQuality::kOk) continue;
    ++n;
    rows += fmt::format(
        "<tr><td class=\"n\">{}</td><td class=\"{}\">{}</td><td>{}</td><td class=\"n\">{}</td><td "
        "class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td "
        "class=\"n\">{}</td><td>{}</td></tr>\n",
        r.tree_id, TreeQualityName(q), TreeQualityName(q), HtmlEscape(r.quality), Num(r.dbh_cm, 1),
        Num(r.height_m, 1), Num(r.arc_coverage_deg, 0), Num(r.x_m, 2), Num(r.y_m, 2),
        HtmlEscape(r.quality_reason));
  }
  *html += fmt::format("<h2>Flagged and failed trees ({})</h2>\n", n);
  if (n == 0) {
    *html += "<p>Every tree fitted with quality &ldquo;ok&rdquo;.</p>\n";
    return;
  }
  *html +=
      "<table>\n<tr><th>tree_id</th><th>class</th><th>quality</th><th>DBH (cm)</th><th>height "
      "(m)</th><th>arc "
      "(deg)</th><th>x (m)</th><th>y (m)</th><th>reason</th></tr>\n" +
      rows + "</table>\n";
}

void ClassTable(std::string* html, const PlotStats& s) {
  *html += fmt::format("<h2>DBH classes ({} cm)</h2>\n", FormatFixed(s.dbh_class_width_cm, 1, false));
  if (s.dbh_classes.empty()) {
    *html += "<p>No trees counted.</p>\n";
    return;
  }
  *html +=
      "<table>\n<tr><th>DBH from (cm)</th><th>to (cm)</th><th>trees</th><th>stems / ha</th><th>basal area "
      "m&sup2; / ha</th></tr>\n";
  for (const DbhClass& c : s.dbh_classes) {
    *html += fmt::format(
        "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td "
        "class=\"n\">{}</td></tr>\n",
        Num(c.lower_cm, 1), Num(c.upper_cm, 1), c.count, Num(c.stems_per_ha, 1),
        Num(c.basal_area_m2_per_ha, 2));
  }
  *html += fmt::format(
      "<tr><th colspan=\"2\">all</th><th class=\"n\">{}</th><th class=\"n\">{}</th><th "
      "class=\"n\">{}</th></tr>\n"
      "</table>\n",
      s.n_trees, Num(s.stems_per_ha, 1), Num(s.basal_area_m2_per_ha, 2));
}

void QualityCounts(std::string* html, const std::vector<TreeRow>& trees) {
  std::map<std::string, int> by_quality;
  for (const TreeRow& r : trees) ++by_quality[r.quality.empty() ? "(none)" : r.quality];
  *html += "<h2>Fit quality</h2>\n<table>\n<tr><th>quality</th><th>trees</th></tr>\n";
  for (const auto& [quality, count] : by_quality) {
    *html += fmt::format("<tr><td>{}</td><td class=\"n\">{}</td></tr>\n", HtmlEscape(quality), count);
  }
  *html += "</table>\n";
}

void RunInfo(std::string* html, const nlohmann::ordered_json& info) {
  if (!info.is_object()) return;
  for (auto it = info.begin(); it != info.end(); ++it) {
    *html += "<h2>" + HtmlEscape(it.key()) + "</h2>\n";
    std::vector<std::pair<std::string, std::string>> rows;
    Flatten(it.value(), "", &rows);
    *html += "<table>\n";
    for (const auto& [key, value] : rows) {
      *html += "<tr><th>" + HtmlEscape(key.empty() ? it.key() : key) + "</th><td>" + HtmlEscape(value) +
               "</td></tr>\n";
    }
    *html += "</table>\n";
  }
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string HtmlReport(const HtmlReportInput& in) {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + HtmlEscape(in.title) + "</title>\n<style>\n" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + HtmlEscape(in.title) + "</h1>\n";
  if (!in.subtitle.empty()) html += "<p class=\"sub\">" + HtmlEscape(in.subtitle) + "</p>\n";
  Headline(&html, in.stats);
  html += "<h2>Stem map</h2>\n";
  Image(&html, in.stem_map_png, "Stem map: trees over the DEM hillshade, circle size by DBH");
  html +=
      "<p class=\"note\">Green: fit ok; orange: flagged (DBH less certain); red cross: failed (no DBH). "
      "Circle size grows with DBH (not to map scale). Blue outline: the plot area.</p>\n";
  html += "<h2>Diameter and height</h2>\n";
  Image(&html, in.dbh_histogram_png, "Histogram of trees per DBH class");
  Image(&html, in.height_dbh_png, "Tree height over DBH");
  ClassTable(&html, in.stats);
  FlaggedTable(&html, in.trees);
  QualityCounts(&html, in.trees);
  RunInfo(&html, in.run_info);
  html += "<p class=\"note\">Every tree is in trees.csv and trees.geojson next to this file.</p>\n";
  html += "</body>\n</html>\n";
  return html;
}

}  // namespace forestinv::report
