#include "forestinv/report/tree_table.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "forestinv/report/csv_text.hpp"

namespace forestinv::report {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The decimals of each numeric column (trees.csv and trees.geojson agree).
constexpr int kPositionDecimals = 3;
constexpr int kDbhDecimals = 2;
constexpr int kBasalAreaDecimals = 5;
constexpr int kArcDecimals = 1;
constexpr int kDegreeDecimals = 8;

// `value` rounded to `decimals` as the CSV shows it; null when unknown.
nlohmann::ordered_json Rounded(double value, int decimals) {
  if (!std::isfinite(value)) return nullptr;
  const double scale = std::pow(10.0, decimals);
  const double r = std::round(value * scale) / scale;
  return r == 0 ? 0.0 : r;  // no -0
}

}  // namespace

TreeQuality ClassifyTree(const TreeRow& row) {
  if (!(row.dbh_cm > 0) || !std::isfinite(row.dbh_cm) || row.quality == "failed") return TreeQuality::kFailed;
  return row.quality == "ok" ? TreeQuality::kOk : TreeQuality::kFlagged;
}

const char* TreeQualityName(TreeQuality quality) {
  switch (quality) {
    case TreeQuality::kOk:
      return "ok";
    case TreeQuality::kFlagged:
      return "flagged";
    case TreeQuality::kFailed:
      break;
  }
  return "failed";
}

double BasalAreaM2(double dbh_cm) {
  const double d_m = dbh_cm / 100.0;
  return kPi / 4.0 * d_m * d_m;
}

std::vector<TreeRow> SortedByTreeId(const std::vector<TreeRow>& rows) {
  std::vector<TreeRow> sorted = rows;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const TreeRow& a, const TreeRow& b) { return a.tree_id < b.tree_id; });
  return sorted;
}

std::string TreesCsv(const std::vector<TreeRow>& rows, bool decimal_comma) {
  CsvText csv({"tree_id", "x_m", "y_m", "latitude_deg", "longitude_deg", "z_base_m", "dbh_cm", "height_m", "basal_area_m2", "fit_rmse_cm",
               "arc_coverage_deg", "n_points", "quality", "quality_reason"},
              decimal_comma);
  for (const TreeRow& r : SortedByTreeId(rows)) {
    csv.Add(r.tree_id)
        .Add(r.x_m, kPositionDecimals)
        .Add(r.y_m, kPositionDecimals)
        .Add(r.latitude_deg, kDegreeDecimals)
        .Add(r.longitude_deg, kDegreeDecimals)
        .Add(r.z_base_m, kPositionDecimals)
        .Add(r.dbh_cm, kDbhDecimals)
        .Add(r.height_m, kPositionDecimals)
        .Add(r.basal_area_m2, kBasalAreaDecimals)
        .Add(r.fit_rmse_cm, kDbhDecimals)
        .Add(r.arc_coverage_deg, kArcDecimals)
        .Add(r.n_points)
        .Add(r.quality)
        .Add(r.quality_reason);
    csv.EndRow();
  }
  return csv.Text();
}

std::string TreesGeoJson(const std::vector<TreeRow>& rows, const std::string& crs_name) {
  // One feature a line: small, and a diff between runs shows the trees that changed.
  std::string out = "{\"type\":\"FeatureCollection\",";
  if (!crs_name.empty()) {
    const nlohmann::ordered_json crs = {{"type", "name"}, {"properties", {{"name", crs_name}}}};
    out += "\"crs\":" + crs.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + ",";
  }
  out += "\"features\":[";
  bool wgs84 = crs_name.empty(), any_position = false;
  for (const TreeRow& r : rows) {
    if (!std::isfinite(r.x_m) || !std::isfinite(r.y_m)) continue;
    any_position = true;
    wgs84 = wgs84 && std::isfinite(r.latitude_deg) && std::isfinite(r.longitude_deg);
  }
  wgs84 = wgs84 && any_position;
  bool first = true;
  for (const TreeRow& r : SortedByTreeId(rows)) {
    nlohmann::ordered_json f;
    f["type"] = "Feature";
    if (wgs84 && std::isfinite(r.x_m) && std::isfinite(r.y_m)) {
      f["geometry"] = {{"type", "Point"},
                       {"coordinates",
                        {Rounded(r.longitude_deg, kDegreeDecimals), Rounded(r.latitude_deg, kDegreeDecimals)}}};
    } else if (std::isfinite(r.x_m) && std::isfinite(r.y_m)) {
      f["geometry"] = {
          {"type", "Point"},
          {"coordinates", {Rounded(r.x_m, kPositionDecimals), Rounded(r.y_m, kPositionDecimals)}}};
    } else {
      f["geometry"] = nullptr;
    }
    nlohmann::ordered_json& p = f["properties"];
    p["tree_id"] = r.tree_id;
    p["x_m"] = Rounded(r.x_m, kPositionDecimals);
    p["y_m"] = Rounded(r.y_m, kPositionDecimals);
    p["latitude_deg"] = Rounded(r.latitude_deg, kDegreeDecimals);
    p["longitude_deg"] = Rounded(r.longitude_deg, kDegreeDecimals);
    p["z_base_m"] = Rounded(r.z_base_m, kPositionDecimals);
    p["dbh_cm"] = Rounded(r.dbh_cm, kDbhDecimals);
    p["height_m"] = Rounded(r.height_m, kPositionDecimals);
    p["basal_area_m2"] = Rounded(r.basal_area_m2, kBasalAreaDecimals);
    p["fit_rmse_cm"] = Rounded(r.fit_rmse_cm, kDbhDecimals);
    p["arc_coverage_deg"] = Rounded(r.arc_coverage_deg, kArcDecimals);
    p["n_points"] = r.n_points;
    p["quality"] = r.quality;
    p["quality_reason"] = r.quality_reason;
    p["quality_class"] = TreeQualityName(ClassifyTree(r));
    // Invalid UTF-8 in a reason becomes U+FFFD instead of an exception.
    out += (first ? "\n" : ",\n") + f.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    first = false;
  }
  out += "\n]}\n";
  return out;
}

}  // namespace forestinv::report
