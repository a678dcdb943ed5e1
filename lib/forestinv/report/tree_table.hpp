#pragma once
// The per-tree table a forester opens: trees.csv (one row per tree, units in
// the column names) and trees.geojson (the same rows as points, for QGIS).
//
// A TreeRow is filled from the fit-dbh result (trees::StemFit) by the report
// stage: x_m, y_m the stem centre at breast height, z_base_m where the stem
// axis meets the ground, dbh_cm = 100·dbh_m, basal_area_m2 = BasalAreaM2(dbh_cm),
// fit_rmse_cm = 100·rmse_m, n_points = num_points, quality and its reason as
// fit-dbh wrote them. Unknown values are NaN and become empty cells (JSON null).
#include <limits>
#include <string>
#include <vector>

namespace forestinv::report {

struct TreeRow {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  int tree_id = -1;
  double x_m = kNaN, y_m = kNaN;   // stem centre at breast height, map frame
  // The same place in WGS84 when the survey was georeferenced (GNSS), else NaN.
  double latitude_deg = kNaN, longitude_deg = kNaN;
  double z_base_m = kNaN;          // ground at the stem base
  double dbh_cm = kNaN;            // diameter at breast height
  double height_m = kNaN;          // tree height above the ground
  double basal_area_m2 = kNaN;     // π/4 · DBH², the stem's cross-section at breast height
  double fit_rmse_cm = kNaN;       // circle/section fit RMSE of the inliers
  double arc_coverage_deg = kNaN;  // angle of the stem's circumference seen
  int n_points = 0;                // points in the DBH slices used
  std::string quality;             // "ok", or a flag ("partial_arc", "poor_fit", ... "failed")
  std::string quality_reason;      // the figures behind the flag, for people
};

// How a row counts: kOk ("ok"); kFailed, no usable DBH (DBH not finite or
// not > 0, or quality "failed"); kFlagged, a DBH under any other flag.
enum class TreeQuality { kOk, kFlagged, kFailed };
TreeQuality ClassifyTree(const TreeRow& row);
const char* TreeQualityName(TreeQuality quality);  // "ok", "flagged", "failed"

// π/4 · (dbh_cm / 100)² in m²; NaN for an unknown DBH.
double BasalAreaM2(double dbh_cm);

// The rows ordered by tree_id (rows with equal ids keep their order).
std::vector<TreeRow> SortedByTreeId(const std::vector<TreeRow>& rows);

// trees.csv: header
//   tree_id,x_m,y_m,latitude_deg,longitude_deg,z_base_m,dbh_cm,height_m,
//   basal_area_m2,fit_rmse_cm,arc_coverage_deg,n_points,quality,quality_reason
// then one row per tree ordered by tree_id. Decimals: positions and heights 3
// (mm), latitude and longitude 8 (~1 mm), dbh_cm and fit_rmse_cm 2 (0.1 mm),
// basal_area_m2 5 (0.1 cm²), arc_coverage_deg 1. With decimal_comma: ';'
// separators and decimal commas.
std::string TreesCsv(const std::vector<TreeRow>& rows, bool decimal_comma = false);

// trees.geojson: a FeatureCollection with one Point feature per tree
// (ordered by tree_id; null geometry when the position is unknown) whose
// properties are every column of trees.csv plus "quality_class"
// (TreeQualityName), numbers rounded as in trees.csv and null when unknown.
// Coordinates: [longitude_deg, latitude_deg] (RFC 7946's WGS 84, so any GIS
// places the trees on the Earth) when crs_name is empty and every positioned
// row has them; otherwise [x_m, y_m] as given, with a non-empty crs_name
// written as the legacy (2008) GeoJSON "crs" member that QGIS reads.
// One feature a line.
std::string TreesGeoJson(const std::vector<TreeRow>& rows, const std::string& crs_name = "");

}  // namespace forestinv::report
