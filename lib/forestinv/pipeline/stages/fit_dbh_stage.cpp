#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/pipeline/work_dir.hpp"
#include "forestinv/trees/tree_height.hpp"

namespace forestinv::pipeline {
namespace {

constexpr const char* kInput = "cluster/map.pcd";

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double NumberFrom(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {Number(v.x()), Number(v.y()), Number(v.z())}; }

Eigen::Vector3d VecFrom(const nlohmann::json& j, const char* key) {
  Eigen::Vector3d v = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() != 3) return v;
  for (int k = 0; k < 3; ++k) {
    if (!(*it)[k].is_null()) v[k] = (*it)[k].get<double>();
  }
  return v;
}

class FitDbhStage : public Stage {
 public:
  std::string_view Name() const override { return "fit-dbh"; }
  std::string_view Description() const override {
    return "Measure each stem: DBH by circle fits at breast height, position, lean, height, fit quality";
  }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {kInput}; }
  std::vector<std::string> Outputs() const override { return {"fit-dbh/stems.json"}; }
  nlohmann::json Params(const config::Config& config) const override {
    const nlohmann::json all = config.ToJson();
    return {{"fit_dbh", all["fit_dbh"]}, {"seed", all["general"]["seed"]}};
  }
  int Version() const override { return 2; }  // 2: every tree with points has a position

  StageResult Run(const StageContext& context) const override {
    const std::string input = context.InputPath(kInput);
    const PointCloud map = ReadStageMap(input, kTreeIdField);
    if (!map.HasField(kHeightField)) throw Error(input + ": no height_m field (written by normalize-dem; rerun it)");
    const auto& label = map.Field(kLabelField);
    const auto& tree_id = map.Field(kTreeIdField);
    std::map<int32_t, std::vector<uint32_t>> by_tree;
    std::vector<uint32_t> crown;
    for (size_t i = 0; i < map.size(); ++i) {
      const auto id = static_cast<int32_t>(tree_id[i]);
      const auto c = static_cast<SemanticClass>(static_cast<int>(label[i]));
      if (id > 0) {
        by_tree[id].push_back(static_cast<uint32_t>(i));
      } else if (c == SemanticClass::kFoliage || c == SemanticClass::kTrunk) {
        crown.push_back(static_cast<uint32_t>(i));  // foliage and unclustered trunk (branches)
      }
    }
    std::vector<trees::StemPoints> stems;
    for (auto& [id, indices] : by_tree) stems.push_back({id, std::move(indices)});

    const config::FitDbhOptions& options = context.config->fit_dbh;
    std::vector<trees::StemFit> fits = trees::FitStems(map, stems, options, context.config->general.seed);
    const std::vector<trees::TreeHeight> heights = trees::EstimateTreeHeights(map, stems, fits, crown, options);
    for (size_t k = 0; k < fits.size(); ++k) fits[k].height_m = heights[k].height_m;
    WriteFileAtomic(context.OutputPath("stems.json"), StemFitsToJson(fits).dump(1) + "\n");

    StageResult result;
    std::map<std::string, int> by_quality;
    for (const auto& f : fits) ++by_quality[f.quality];
    result.metrics = {{"trees", fits.size()}, {"quality", by_quality}, {"crown_points", crown.size()}};
    if (fits.empty()) result.warnings.push_back(input + ": no trees to measure (cluster found no stems)");
    const int flagged = static_cast<int>(fits.size()) - (by_quality.count("ok") ? by_quality["ok"] : 0);
    if (flagged > 0) {
      result.warnings.push_back(std::to_string(flagged) + " of " + std::to_string(fits.size()) +
                                " trees flagged (see fit-dbh/stems.json: quality, reason)");
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeFitDbhStage() { return std::make_unique<FitDbhStage>(); }

nlohmann::json StemFitsToJson(const std::vector<trees::StemFit>& fits) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : fits) {
    list.push_back({{"tree_id", f.tree_id},
                    {"quality", f.quality},
                    {"reason", f.reason},
                    {"dbh_m", Number(f.dbh_m)},
                    {"breast_height_centre_m", Vec(f.breast_height_centre_m)},
                    {"base_m", Vec(f.base_m)},
                    {"axis_direction", Vec(f.axis_direction)},
                    {"lean_deg", Number(f.lean_deg)},
                    {"rmse_m", Number(f.rmse_m)},
                    {"ellipticity", Number(f.ellipticity)},
                    {"arc_coverage_deg", Number(f.arc_coverage_deg)},
                    {"num_points", f.num_points},
                    {"num_inliers", f.num_inliers},
                    {"slices_used", f.slices_used},
                    {"height_m", Number(f.height_m)}});
  }
  return list;
}

std::vector<trees::StemFit> StemFitsFromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_array()) throw Error(source + ": not a list of stem fits");
  std::vector<trees::StemFit> fits;
  try {
    for (const auto& j : json) {
      trees::StemFit f;
      f.tree_id = j.at("tree_id").get<int32_t>();
      f.quality = j.at("quality").get<std::string>();
      f.ok = f.quality == "ok";
      f.reason = j.value("reason", "");
      f.dbh_m = NumberFrom(j, "dbh_m");
      f.breast_height_centre_m = VecFrom(j, "breast_height_centre_m");
      f.base_m = VecFrom(j, "base_m");
      f.axis_direction = VecFrom(j, "axis_direction");
      f.lean_deg = NumberFrom(j, "lean_deg");
      f.rmse_m = NumberFrom(j, "rmse_m");
      f.ellipticity = NumberFrom(j, "ellipticity");
      f.arc_coverage_deg = NumberFrom(j, "arc_coverage_deg");
      f.num_points = j.value("num_points", 0);
      f.num_inliers = j.value("num_inliers", 0);
      f.slices_used = j.value("slices_used", 0);
      f.height_m = NumberFrom(j, "height_m");
      fits.push_back(f);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": bad stem fit: " + e.what());
  }
  return fits;
}

}  // namespace forestinv::pipeline
