#include "forestinv/pipeline/stages.hpp"

namespace forestinv::pipeline {
namespace {

StageList MakeStages() {
  StageList stages;
  // In data-path order (ARCHITECTURE.md §1): odometry, segment, normalize-dem,
  // cluster, fit-dbh, report — each appended by the issue that implements it.
  return stages;
}

}  // namespace

const StageList& Stages() {
  static const StageList stages = MakeStages();
  return stages;
}

}  // namespace forestinv::pipeline
