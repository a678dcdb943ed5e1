// `forestinv evaluate segmentation`: the network's per-point labels on
// labelled scans, scored like SemanticKITTI; optionally the geometric
// segmenter on the same points of a simulated survey.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/evaluate_segmentation.hpp"
#include "forestinv/pipeline/network_labels.hpp"

namespace forestinv::app {
namespace {

struct SegmentationArgs {
  std::vector<std::string> sources;
  std::string model;
  int stride = 1;
  std::string lidar_topic;
  std::string kitti_classes;
  bool geometric = false;
  std::string labelled_map_out;
  std::string work_dir;
  double match_distance_m = 0.1;
  bool json = false;
  int threads = 1;
};

nlohmann::json MetricsJson(const eval::SegmentationMetrics& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json iou = nlohmann::json::object();
  for (int c = 1; c < kNumSemanticClasses; ++c) iou[SemanticClassName(static_cast<SemanticClass>(c))] = num(m.iou[c]);
  // confusion[truth class][predicted class]: point counts.
  nlohmann::json confusion = nlohmann::json::object();
  for (int t = 1; t < kNumSemanticClasses; ++t) {
    nlohmann::json row = nlohmann::json::object();
    for (int p = 0; p < kNumSemanticClasses; ++p) {
      row[SemanticClassName(static_cast<SemanticClass>(p))] = m.confusion[t][p];
    }
    confusion[SemanticClassName(static_cast<SemanticClass>(t))] = row;
  }
  return {{"iou", iou},
          {"confusion", confusion},
          {"miou", num(m.miou)},
          {"overall_accuracy", num(m.overall_accuracy)},
          {"evaluated_points", m.evaluated_points},
          {"ignored_points", m.ignored_points}};
}

// --work: the segment stage's map of a run on the one simulated source.
int RunStageMap(const SegmentationArgs& a) {
  if (a.sources.size() != 1) throw Error("evaluate segmentation: --work takes one simulated source");
  if (a.geometric || !a.model.empty()) {
    throw Error("evaluate segmentation: --work scores a run's labelled map; it takes no --map or --model");
  }
  if (!(a.match_distance_m > 0) || !std::isfinite(a.match_distance_m)) {
    throw Error("evaluate segmentation: --match-distance must be > 0 (m)");
  }
  const pipeline::StageMapEvalResult r =
      pipeline::EvaluateStageMapOnTruth(a.sources.front(), a.work_dir, a.match_distance_m, a.labelled_map_out);
  if (a.json) {
    nlohmann::json j = {{"work", a.work_dir},
                        {"map_points", r.map_points},
                        {"matched_points", r.matched},
                        {"unmatched_points", r.unmatched},
                        {"match_distance_m", a.match_distance_m},
                        {"trajectory_aligned", r.aligned},
                        {"segment_map", MetricsJson(r.metrics)}};
    if (r.aligned) j["alignment_ate_rmse_m"] = r.ate_rmse_m;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format(
      "{}/segment/map.pcd: {} points, {} scored by the class of the nearest truth point within {:.2f} m ({} farther "
      "not scored){}\n",
      a.work_dir, r.map_points, r.matched, a.match_distance_m, r.unmatched,
      r.aligned ? fmt::format("; trajectory aligned to the truth, ATE {:.2f} cm", 100 * r.ate_rmse_m)
                : std::string("; no trajectory: the map taken in the truth's frame"));
  std::cout << r.metrics.Format();
  return 0;
}

int RunSegmentation(const SegmentationArgs& a) {
  if (!a.labelled_map_out.empty()) {
    // Checked before the evaluation's minutes are spent.
    const std::filesystem::path out(a.labelled_map_out);
    if (!io::IsPointCloudFile(a.labelled_map_out)) {
      throw Error(a.labelled_map_out + ": --write-map takes a .pcd, .las or .ply file");
    }
    const std::filesystem::path dir = out.parent_path().empty() ? "." : out.parent_path();
    if (!std::filesystem::is_directory(dir)) throw Error(a.labelled_map_out + ": folder " + dir.string() + " does not exist");
    if (a.sources.size() != 1) throw Error("evaluate segmentation: --write-map takes one simulated source");
  }
  if (!a.work_dir.empty()) return RunStageMap(a);
  pipeline::SegmentationEvalJob job;
  job.sources = a.sources;
  job.model_path = a.model;
  if (job.model_path.empty()) {
    for (const std::string& dir : pipeline::ModelDirs()) {
      const std::string p = dir + "/mid360.pt";
      if (std::ifstream(p).good()) {
        job.model_path = p;
        break;
      }
    }
    if (job.model_path.empty()) throw Error("evaluate segmentation: no --model given and no shipped mid360.pt found");
  }
  job.stride = a.stride;
  job.input.lidar_topic = a.lidar_topic;
  job.kitti_class_map = a.kitti_classes;
  job.threads = a.threads;
  job.fuse_on_truth_map = a.geometric || !a.labelled_map_out.empty();
  const pipeline::SegmentationEvalResult r = pipeline::EvaluateNetworkOnScans(job);
  nlohmann::json j = {{"model", job.model_path},
                      {"scans", r.scans},
                      {"ms_per_scan_median", r.ms_per_scan_median},
                      {"ms_per_scan_p95", r.ms_per_scan_p95},
                      {"network", MetricsJson(r.metrics)}};
  eval::SegmentationMetrics geometric;
  std::vector<uint8_t> geometric_labels;
  if (r.fused) {
    j["network_fused_on_truth_map"] = MetricsJson(r.fused_metrics);
    j["network_refined_on_truth_map"] = MetricsJson(r.refined_metrics);
  }
  if (a.geometric) {
    geometric = pipeline::EvaluateGeometricOnTruthMap(a.sources.front(), config::SegmentOptions{}, &geometric_labels);
    j["geometric_on_truth_map"] = MetricsJson(geometric);
  }
  if (!a.labelled_map_out.empty()) {
    std::vector<std::pair<std::string, std::vector<uint8_t>>> classes{{"network", r.fused_labels},
                                                                      {"refined", r.refined_labels}};
    if (a.geometric) classes.emplace_back("geometric", std::move(geometric_labels));
    pipeline::WriteTruthMapWithClasses(a.sources.front(), a.labelled_map_out, classes);
  }
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("segmentation: {} scans labelled by {} ({:.1f} ms per scan median, {:.1f} p95)\n",
                           r.scans, job.model_path, r.ms_per_scan_median, r.ms_per_scan_p95);
  std::cout << r.metrics.Format();
  if (r.fused) {
    std::cout << "\nnetwork labels of every scan fused on " << a.sources.front() << "/truth_map.pcd:\n"
              << r.fused_metrics.Format();
    std::cout << "\nthe fused labels refined with the map's geometry (trunk confirmed by the geometric segmenter, "
                 "stems tracked into the crown, logs and rocks found as bumps over the ground),\nas the segment stage does:\n"
              << r.refined_metrics.Format();
  }
  if (a.geometric) std::cout << "\ngeometric segmenter on the same map:\n" << geometric.Format();
  if (!a.labelled_map_out.empty()) {
    std::cout << "\ntruth map with the classes of each segmenter (fields network, refined" << (a.geometric ? ", geometric" : "")
              << ") → " << a.labelled_map_out << "\n";
  }
  return 0;
}

}  // namespace

void AddEvaluateSegmentationCommand(CLI::App* evaluate, int* exit_code) {
  auto a = std::make_shared<SegmentationArgs>();
  CLI::App* s = evaluate->add_subcommand(
      "segmentation",
      "Per-class IoU, mIoU and overall accuracy (SemanticKITTI definitions) of the range-image network on labelled "
      "scans");
  s->add_option("DATA", a->sources, "Labelled sources: `forestinv simulate` folders, SemanticKITTI sequences, or folders of labelled "
                 ".pcd/.las/.ply scans (as train-seg)")
      ->required();
  s->add_option("--model", a->model, "Model file (default: the shipped mid360.pt)");
  s->add_option("--stride", a->stride, "Every n-th scan")->capture_default_str()->check(CLI::PositiveNumber);
  s->add_option("--lidar-topic", a->lidar_topic, "PointCloud2 topic of the survey logs");
  s->add_option("--kitti-classes", a->kitti_classes, "SemanticKITTI label ids to classes: \"id:class,...\"");
  s->add_flag("--map", a->geometric,
              "One simulated source: also score the network's labels of all scans fused on its truth_map.pcd (as "
              "fused, and refined with the map's geometry as the segment stage does), and the geometric segmenter "
              "on the same map");
  s->add_option("--write-map", a->labelled_map_out,
                "With one simulated source: write its truth map (.pcd/.las/.ply) with the fused network class in a "
                "`network` field, refined with the map's geometry in `refined` (and with --map the geometric segmenter's in `geometric`) beside the true `label`; with --work the run's map "
                "with the matched truth in `truth` and `truth_tree_id`");
  s->add_option("--work", a->work_dir,
                "Score instead the segment stage's labelled map of a run (WORK/segment/map.pcd) on the one simulated "
                "source: each point gets the true class of the nearest truth_map.pcd point, after aligning the run's "
                "trajectory to the survey's");
  s->add_option("--match-distance", a->match_distance_m,
                "With --work: map points farther than this from every truth point are not scored (m); far points "
                "carry the run's attitude error times their range (a VLP-16 backpack transect: half its points "
                "beyond 0.1 m)")
      ->capture_default_str();
  s->add_option("-j,--threads", a->threads, "Network threads")->capture_default_str()->check(CLI::PositiveNumber);
  s->add_flag("--json", a->json, "Print JSON instead of text");
  s->callback([a, exit_code] { *exit_code = RunSegmentation(*a); });
}

}  // namespace forestinv::app
