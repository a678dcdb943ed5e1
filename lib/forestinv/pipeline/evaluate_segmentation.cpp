#include "forestinv/pipeline/evaluate_segmentation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include "forestinv/core/error.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/eval/trajectory_metrics.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"
#include "forestinv/segment/label_fusion.hpp"
#include "forestinv/segment/network_refinement.hpp"
#include "forestinv/segment/range_segmenter.hpp"
#include "forestinv/trees/spatial_grid.hpp"

namespace forestinv::pipeline {
namespace {

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

SegmentationEvalResult EvaluateNetworkOnScans(const SegmentationEvalJob& job) {
  if (job.sources.empty()) throw Error("evaluate segmentation: no labelled source given");
  segment::RangeSegmenterOptions options;
  options.threads = std::max(1, job.threads);
  const segment::RangeSegmenter segmenter(job.model_path, options);
  const auto kitti = ParseKittiClassMap(job.kitti_class_map);
  config::InputOptions input = job.input;
  int stride = job.stride;
  // The truth map holds every simulated point, scan after scan: the fused
  // evaluation walks it in step with the scans, so none may be skipped.
  PointCloud truth_map;
  std::vector<uint8_t> truth_map_labels;
  std::unique_ptr<segment::LabelFusion> fusion;
  if (job.fuse_on_truth_map) {
    if (job.sources.size() != 1) throw Error("evaluate segmentation: the fused evaluation takes one source");
    const std::string path = (std::filesystem::path(job.sources[0]) / "truth_map.pcd").string();
    if (!std::filesystem::exists(path)) throw Error(job.sources[0] + ": no truth_map.pcd for the fused evaluation");
    truth_map = io::ReadPointCloud(path);
    const std::vector<double>& l = truth_map.Field("label");
    truth_map_labels.assign(l.begin(), l.end());
    input.min_range_m = 0;
    stride = 1;
    segment::LabelFusionOptions f;
    f.voxel_m = job.fusion_voxel_m;
    f.range_scale_m = job.fusion_range_scale_m;
    fusion = std::make_unique<segment::LabelFusion>(f);
  }
  SegmentationEvalResult r;
  std::vector<double> ms;
  size_t next_map_point = 0;
  for (const std::string& source : job.sources) {
    const size_t total = CountLabelledScans(source, input);
    Progress progress("evaluate segmentation", (total + stride - 1) / stride, "scans");
    ReadLabelledScans(source, input, stride, kitti, [&](const LabelledScan& s) {
      const auto start = std::chrono::steady_clock::now();
      const segment::ScanLabels labels = segmenter.Label(s.scan);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      for (size_t i = 0; i < s.label.size(); ++i) r.metrics.Add(s.label[i], labels.label[i]);
      if (fusion) {
        const size_t n = s.scan.size();
        if (next_map_point + n > truth_map.size()) throw Error(source + ": truth_map.pcd has fewer points than the scans");
        std::vector<Eigen::Vector3d> in_map(truth_map.xyz.begin() + static_cast<std::ptrdiff_t>(next_map_point),
                                            truth_map.xyz.begin() + static_cast<std::ptrdiff_t>(next_map_point + n));
        std::vector<float> range(n);
        for (size_t i = 0; i < n; ++i) {
          range[i] = static_cast<float>(s.scan.xyz[i].norm());
          if (truth_map_labels[next_map_point + i] != s.label[i]) {
            throw Error(source + ": truth_map.pcd is not the scans' points in order");
          }
        }
        fusion->AddScan(in_map, labels.label, labels.confidence, range);
        next_map_point += n;
      }
      ++r.scans;
      progress.Advance();
    });
    progress.Finish();
  }
  r.metrics.Finish();
  if (fusion) {
    if (next_map_point != truth_map.size()) throw Error(job.sources[0] + ": truth_map.pcd has more points than the scans");
    r.fused = true;
    r.fused_labels = fusion->Labels(truth_map.xyz, nullptr);
    r.refined_labels = r.fused_labels;
    segment::RefineWithGeometry(truth_map, job.segment, &r.refined_labels);
    r.refined_metrics = eval::EvaluateSegmentation(truth_map_labels, r.refined_labels);
    r.fused_metrics = eval::EvaluateSegmentation(truth_map_labels, r.fused_labels);
  }
  r.ms_per_scan_median = Quantile(ms, 0.5);
  r.ms_per_scan_p95 = Quantile(ms, 0.95);
  return r;
}

namespace {

// Through a temporary file of the same extension (it picks the format): a
// failed write never leaves half a map under the name asked for.
void WriteCloudAtomically(const std::string& path, const PointCloud& map) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() / (target.stem().string() + ".partial" + target.extension().string());
  try {
    io::WritePointCloud(tmp.string(), map);
    std::filesystem::rename(tmp, target);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

}  // namespace

void WriteTruthMapWithClasses(const std::string& sim_folder, const std::string& path,
                              const std::vector<std::pair<std::string, std::vector<uint8_t>>>& classes) {
  const std::string map_path = (std::filesystem::path(sim_folder) / "truth_map.pcd").string();
  if (!std::filesystem::exists(map_path)) throw Error(sim_folder + ": no truth_map.pcd");
  PointCloud map = io::ReadPointCloud(map_path);
  for (const auto& [name, labels] : classes) {
    if (labels.size() != map.size()) {
      throw Error(map_path + ": " + std::to_string(map.size()) + " points but " + std::to_string(labels.size()) +
                  " '" + name + "' classes");
    }
    std::vector<double>& field = map.AddField(name, FieldType::kUInt8);
    field.assign(labels.begin(), labels.end());
  }
  WriteCloudAtomically(path, map);
}

eval::SegmentationMetrics EvaluateGeometricOnTruthMap(const std::string& sim_folder,
                                                      const config::SegmentOptions& options,
                                                      std::vector<uint8_t>* labels_out) {
  const std::string path = (std::filesystem::path(sim_folder) / "truth_map.pcd").string();
  if (!std::filesystem::exists(path)) {
    throw Error(sim_folder + ": no truth_map.pcd to score the geometric segmenter on (simulate with "
                "run.write_truth_map=true)");
  }
  PointCloud map = io::ReadPointCloud(path);
  const std::vector<double>& field = map.Field("label");
  std::vector<uint8_t> truth(field.begin(), field.end());
  map.RemoveField("label");
  map.RemoveField("tree_id");
  segment::SegmentStats stats;
  std::vector<uint8_t> labels = segment::SegmentGeometric(map, options, &stats);
  eval::SegmentationMetrics metrics = eval::EvaluateSegmentation(truth, labels);
  if (labels_out) *labels_out = std::move(labels);
  return metrics;
}

std::vector<eval::TimedPose> ReadTimedPoses(const std::string& path) {
  std::vector<eval::TimedPose> poses;
  for (const io::StampedPose& p : io::ReadTum(path)) poses.push_back({p.stamp_ns, p.world_from_body});
  if (poses.empty()) throw Error(path + ": no poses");
  return poses;
}

StageMapEvalResult EvaluateStageMapOnTruth(const std::string& sim_folder, const std::string& work_dir,
                                           double max_distance_m, const std::string& labelled_map_out) {
  if (!(max_distance_m > 0) || !std::isfinite(max_distance_m)) {
    throw Error("evaluate segmentation: the match distance must be > 0");
  }
  namespace fs = std::filesystem;
  const std::string map_path = (fs::path(work_dir) / "segment" / "map.pcd").string();
  const std::string truth_path = (fs::path(sim_folder) / "truth_map.pcd").string();
  if (!fs::exists(map_path)) throw Error(map_path + ": not found (run the segment stage on the survey first)");
  if (!fs::exists(truth_path)) throw Error(sim_folder + ": no truth_map.pcd (simulate with run.write_truth_map=true)");
  PointCloud map = io::ReadPointCloud(map_path);
  const PointField* label = map.FindField("label");
  if (label == nullptr) throw Error(map_path + ": no label field");
  const PointCloud truth = io::ReadPointCloud(truth_path);
  const PointField* truth_label = truth.FindField("label");
  if (truth_label == nullptr) throw Error(truth_path + ": no label field");

  StageMapEvalResult r;
  r.map_points = map.size();
  const std::string estimate_path = (fs::path(work_dir) / "odometry" / "trajectory.tum").string();
  const std::string truth_trajectory_path = (fs::path(sim_folder) / "trajectory.tum").string();
  if (fs::exists(estimate_path)) {
    if (!fs::exists(truth_trajectory_path)) throw Error(truth_trajectory_path + ": not found");
    const eval::TrajectoryMetrics m =
        eval::EvaluateTrajectory(ReadTimedPoses(estimate_path), ReadTimedPoses(truth_trajectory_path));
    for (auto& p : map.xyz) p = m.alignment.Apply(p);
    r.aligned = true;
    r.ate_rmse_m = m.ate_translation_m.rmse;
  }
  // Each map point's nearest truth point within the distance (ties: the lower index).
  const trees::SpatialGrid grid(truth.xyz, max_distance_m);
  std::vector<int64_t> nearest(map.size(), -1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, map.size(), 4096), [&](const tbb::blocked_range<size_t>& b) {
    for (size_t i = b.begin(); i != b.end(); ++i) {
      double best = std::numeric_limits<double>::infinity();
      grid.ForEachWithin(map.xyz[i], max_distance_m, [&](uint32_t k, double d2) {
        if (d2 < best || (d2 == best && static_cast<int64_t>(k) < nearest[i])) {
          best = d2;
          nearest[i] = k;
        }
      });
    }
  });
  std::vector<uint8_t> t, e;
  t.reserve(map.size());
  e.reserve(map.size());
  for (size_t i = 0; i < map.size(); ++i) {
    if (nearest[i] < 0) {
      ++r.unmatched;
      continue;
    }
    t.push_back(static_cast<uint8_t>(truth_label->values[static_cast<size_t>(nearest[i])]));
    e.push_back(static_cast<uint8_t>(label->values[i]));
  }
  r.matched = t.size();
  r.metrics = eval::EvaluateSegmentation(t, e);
  if (!labelled_map_out.empty()) {
    const PointField* tree = truth.FindField("tree_id");
    std::vector<double>& truth_class = map.AddField("truth", FieldType::kUInt8);
    std::vector<double>& truth_tree = map.AddField("truth_tree_id", FieldType::kInt32);
    for (size_t i = 0; i < map.size(); ++i) {
      const int64_t n = nearest[i];
      truth_class[i] = n < 0 ? 0 : truth_label->values[static_cast<size_t>(n)];
      truth_tree[i] = n < 0 || tree == nullptr ? -1 : tree->values[static_cast<size_t>(n)];
    }
    WriteCloudAtomically(labelled_map_out, map);
  }
  return r;
}

}  // namespace forestinv::pipeline
