#pragma once
// normalize-dem: the labelled map's ground points → a TIN-interpolated DEM
// (GeoTIFF + hillshade PNG preview) and every point's height above it
// (dem/dem_builder.hpp, dem/height_normalize.hpp).
#include <memory>

#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeNormalizeDemStage();

}  // namespace forestinv::pipeline
