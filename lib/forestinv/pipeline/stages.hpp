#pragma once
// The one ordered list of pipeline stages (no self-registration). A stage is
// added here by the issue that makes it work, so `--help` never lists a stage
// that does not.
#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

const StageList& Stages();

}  // namespace forestinv::pipeline
