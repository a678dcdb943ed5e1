#pragma once
// What the report stage writes and how its statistics are taken (config
// section "report"): the tables, plot statistics, charts and HTML report of
// lib/forestinv/report/.
#include <string>
#include <vector>

namespace forestinv::config {

struct ReportOptions {
  // Width of the DBH classes of the class table and histogram (cm); class k
  // holds DBH in [k·width, (k+1)·width).
  double dbh_class_width_cm = 5.0;
  // Trees thinner than this (cm) are left out of the plot statistics (a
  // forester's calliper limit, e.g. 7 cm); 0 counts every tree with a DBH.
  double min_dbh_cm = 0.0;
  // Whether trees with a DBH but a quality flag (partial arc, poor fit, ...)
  // count in the plot statistics. They are real trees, so leaving them out
  // lowers stems/ha; their DBH is less certain, so a forester may prefer to.
  bool count_flagged_trees = true;
  // The plot boundary as x0, y0, x1, y1, ... (m, map frame; at least three
  // vertices, the polygon closes itself). Empty: the plot is the convex hull
  // of the survey's ground coverage. Trees outside the plot are not counted.
  std::vector<double> boundary_xy_m;
  // trees.csv and the other tables with ';' separators and decimal commas, for
  // spreadsheets in locales that read ',' as the decimal mark.
  bool csv_decimal_comma = false;
  // A name for the map's coordinate reference system written into
  // trees.geojson (e.g. "EPSG:25832"); empty for a local map frame.
  std::string crs_name;
  // Also write one point cloud per tree (its stem and crown points).
  bool write_tree_clouds = false;
  // Longer side of the stem map image (pixels).
  int map_image_size_px = 1000;
  // Title at the top of report.html.
  std::string title = "Forest inventory";

  template <class V>
  void Visit(V& v) {
    v("dbh_class_width_cm", dbh_class_width_cm, "width of the DBH classes (cm)");
    v("min_dbh_cm", min_dbh_cm, "trees thinner than this are left out of the plot statistics (cm)");
    v("count_flagged_trees", count_flagged_trees, "flagged trees (with a DBH) count in the plot statistics");
    v("boundary_xy_m", boundary_xy_m,
      "plot boundary x0, y0, x1, y1, ... (m, map frame); empty = convex hull of the ground coverage");
    v("csv_decimal_comma", csv_decimal_comma, "tables with ';' separators and decimal commas");
    v("crs_name", crs_name, "coordinate reference system named in trees.geojson (empty = local frame)");
    v("write_tree_clouds", write_tree_clouds, "also write one point cloud per tree");
    v("map_image_size_px", map_image_size_px, "longer side of the stem map image (pixels)");
    v("title", title, "title of report.html");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
