#pragma once
// cluster: trunk points of the height-normalised map → one cluster per stem
// (trees/stem_clusters.hpp), kept as the map's tree_id field (0 = no tree) and
// listed in cluster/stems.csv.
#include <memory>

#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeClusterStage();

}  // namespace forestinv::pipeline
