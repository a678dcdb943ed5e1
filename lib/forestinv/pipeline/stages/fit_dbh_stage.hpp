#pragma once
// fit-dbh: each stem's DBH, position, lean and height with the quality of the
// fit (trees/stem_fit.hpp, trees/tree_height.hpp), as fit-dbh/stems.json —
// every figure of every fit, flagged ones included, for the report stage and
// for debugging.
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "forestinv/pipeline/stage.hpp"
#include "forestinv/trees/stem_fit.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeFitDbhStage();

// stems.json ↔ fits (NaN ↔ null), so the report reads exactly what fit-dbh wrote.
nlohmann::json StemFitsToJson(const std::vector<trees::StemFit>& fits);
// Throws Error naming `source` when the JSON is not a list of fits.
std::vector<trees::StemFit> StemFitsFromJson(const nlohmann::json& json, const std::string& source);

}  // namespace forestinv::pipeline
