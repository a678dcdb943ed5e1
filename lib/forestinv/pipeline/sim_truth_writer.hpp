#pragma once
// The simulator's ground truth files (data/README.md documents them):
// trees.csv, trajectory.tum, dem.tif and truth_map.pcd.
#include <string>
#include <vector>

#include "forestinv/core/geodesy.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/core/raster.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/sim/ground_truth.hpp"
#include "forestinv/sim/terrain.hpp"

namespace forestinv::pipeline {

// trees.csv: one row per inventory tree (saplings excluded), ordered by tree_id;
// latitude_deg/longitude_deg of the breast-height centre with the world frame
// as the ENU frame `world` (the simulator's gnss.origin_*).
void WriteTruthTrees(const std::string& path, const std::vector<sim::TreeTruth>& trees,
                     const LocalTangentFrame& world);
// saplings.csv: the saplings (thin understory stems, DBH < 7 cm) in trees.csv's
// columns, tree_id −1, −2, ... in scene order. Not inventory trees, but they
// stand in the plot: `evaluate inventory --uncounted` ignores an estimate on one.
void WriteTruthSaplings(const std::string& path, const std::vector<sim::TreeTruth>& trees,
                        const LocalTangentFrame& world);
// Reads a trees.csv or saplings.csv written by the above (for evaluation and tests).
std::vector<sim::TreeTruth> ReadTruthTrees(const std::string& path);

// The true DEM sampled from the terrain's height field at cell centres.
Raster SampleTruthDem(const sim::Terrain& terrain, double cell_size_m);

}  // namespace forestinv::pipeline
