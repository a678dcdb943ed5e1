#pragma once
// segment: a labelled map — every point ground, trunk, foliage or other.
// The map is the input cloud (map input: LAS/PCD/PLY) or odometry/map.pcd
// (survey logs). Its own labels (a `label` field, or LAS classification codes
// with trunks in them, io/las_classes.hpp) or the geometric segmenter
// (segment/geometric_segmenter.hpp), per segment.method.
#include <memory>

#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeSegmentStage();

}  // namespace forestinv::pipeline
