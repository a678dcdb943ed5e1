#include "forestinv/pipeline/stages.hpp"

#include "forestinv/pipeline/stages/cluster_stage.hpp"
#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"
#include "forestinv/pipeline/stages/normalize_dem_stage.hpp"
#include "forestinv/pipeline/stages/odometry_stage.hpp"
#include "forestinv/pipeline/stages/report_stage.hpp"
#include "forestinv/pipeline/stages/segment_stage.hpp"

namespace forestinv::pipeline {
namespace {

StageList MakeStages() {
  StageList stages;
  // In data-path order (ARCHITECTURE.md §1): odometry, segment, normalize-dem,
  // cluster, fit-dbh, report — each appended by the issue that implements it.
  stages.push_back(MakeOdometryStage());
  stages.push_back(MakeSegmentStage());
  stages.push_back(MakeNormalizeDemStage());
  stages.push_back(MakeClusterStage());
  stages.push_back(MakeFitDbhStage());
  stages.push_back(MakeReportStage());
  return stages;
}

}  // namespace

const StageList& Stages() {
  static const StageList stages = MakeStages();
  return stages;
}

}  // namespace forestinv::pipeline
