#include "forestinv/pipeline/evaluate_segmentation.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "forestinv/core/error.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/segment/label_fusion.hpp"
#include "forestinv/segment/network_refinement.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"
#include "forestinv/segment/range_segmenter.hpp"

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
  // Through a temporary file of the same extension (it picks the format): a
  // failed write never leaves half a map under the name asked for.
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

}  // namespace forestinv::pipeline
