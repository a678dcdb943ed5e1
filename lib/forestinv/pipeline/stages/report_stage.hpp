#pragma once
// report: the forester's products from the fits, the DEM and the map —
// trees.csv, trees.geojson, plot_summary.csv, dbh_classes.csv, summary.json,
// the charts, a self-contained report.html (report/report_products.hpp), the
// final map as LAS 1.4 with classes, height above ground and tree_id, and on
// request one LAS per tree (report.write_tree_clouds).
#include <memory>

#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeReportStage();

}  // namespace forestinv::pipeline
