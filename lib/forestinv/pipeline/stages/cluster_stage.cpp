#include "forestinv/pipeline/stages/cluster_stage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/io/csv_writer.hpp"
#include "forestinv/pipeline/stages/stage_maps.hpp"
#include "forestinv/trees/stem_clusters.hpp"

namespace forestinv::pipeline {
namespace {

constexpr const char* kInput = "normalize-dem/map.pcd";
constexpr double kRadToDeg = 57.29577951308232;

void WriteStemsCsv(const std::string& path, const std::vector<trees::StemCluster>& stems) {
  io::CsvWriter csv(path, {"tree_id", "base_x_m", "base_y_m", "base_z_m", "n_points", "min_height_m",
                           "max_height_m", "lean_deg"});
  for (const auto& s : stems) {
    const double lean = std::acos(std::min(1.0, std::abs(s.axis_direction.z()))) * kRadToDeg;
    csv.Add(static_cast<int64_t>(s.tree_id))
        .Add(s.base_xyz_m.x(), 3)
        .Add(s.base_xyz_m.y(), 3)
        .Add(s.base_xyz_m.z(), 3)
        .Add(s.num_points)
        .Add(s.min_height_m, 3)
        .Add(s.max_height_m, 3)
        .Add(lean, 1);
    csv.EndRow();
  }
  csv.Close();
}

class ClusterStage : public Stage {
 public:
  std::string_view Name() const override { return "cluster"; }
  std::string_view Description() const override {
    return "Cluster trunk points into stems (DBSCAN, split/merge) and give each tree a stable id";
  }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {kInput}; }
  std::vector<std::string> Outputs() const override { return {"cluster/map.pcd", "cluster/stems.csv"}; }
  nlohmann::json Params(const config::Config& config) const override {
    return {{"cluster", config.ToJson()["cluster"]}};
  }
  int Version() const override { return 1; }

  StageResult Run(const StageContext& context) const override {
    const std::string input = context.InputPath(kInput);
    PointCloud map = ReadStageMap(input, kHeightField);
    if (!map.HasField(kLabelField)) throw Error(input + ": no label field (written by segment; rerun it)");
    const trees::StemClusterResult clusters = trees::ClusterStems(map, context.config->cluster);
    std::vector<double>& tree_id = map.AddField(kTreeIdField, FieldType::kInt32);
    for (size_t i = 0; i < map.size(); ++i) {
      tree_id[i] = clusters.point_tree_id[i] > 0 ? clusters.point_tree_id[i] : 0;
    }
    WriteStageMap(context.OutputPath("map.pcd"), map);
    WriteStemsCsv(context.OutputPath("stems.csv"), clusters.stems);

    const trees::StemClusterStats& s = clusters.stats;
    StageResult result;
    result.metrics = {{"stems", s.stems},
                      {"band_points", s.band_points},
                      {"noise_points", s.noise_points},
                      {"clusters_found", s.clusters_found},
                      {"splits", s.splits},
                      {"merges", s.merges},
                      {"discarded_high", s.discarded_high},
                      {"discarded_short", s.discarded_short},
                      {"discarded_small", s.discarded_small}};
    if (s.band_points == 0) {
      result.warnings.push_back(fmt::format(
          "{}: no trunk points between {:.2f} and {:.2f} m above ground: no trees (check the segmentation)",
          input, context.config->cluster.band_min_height_m, context.config->cluster.band_max_height_m));
    } else if (s.stems == 0) {
      result.warnings.push_back("no stems among " + std::to_string(s.band_points) +
                                " trunk points in the height band (every cluster was discarded)");
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> MakeClusterStage() { return std::make_unique<ClusterStage>(); }

}  // namespace forestinv::pipeline
