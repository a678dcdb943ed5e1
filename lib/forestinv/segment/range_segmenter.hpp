#pragma once
// Per-scan semantic labels from the range-image network: project the scan,
// run the network, take each pixel's most likely class and its probability,
// and label every point through its neighbourhood in the image
// (knn_backproject.hpp). Loading the model checks it (range_model.hpp).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/segment/knn_backproject.hpp"
#include "forestinv/segment/range_model.hpp"

namespace forestinv::segment {

struct ScanLabels {
  std::vector<uint8_t> label;     // per point: SemanticClass value
  std::vector<float> confidence;  // per point: 0..1 (0 for points no pixel vouched for)
  bool too_few_points = false;    // the scan had fewer than min_points: all "other"
};

struct RangeSegmenterOptions {
  BackProjectOptions back_project;
  // Scans with fewer points are not run through the network: every point is
  // "other" with confidence 0 (counted by the caller).
  size_t min_points = 100;
  int threads = 1;  // intra-op threads of the network
};

class RangeSegmenter {
 public:
  // Throws Error naming the path (see ReadRangeModelMeta).
  RangeSegmenter(const std::string& model_path, const RangeSegmenterOptions& options);
  ~RangeSegmenter();
  RangeSegmenter(RangeSegmenter&&) noexcept;
  RangeSegmenter& operator=(RangeSegmenter&&) noexcept;

  const RangeModelMeta& meta() const;
  // Labels a scan in the LiDAR frame (fields "intensity", "ring" when present).
  // Not safe to call from several threads at once; the network itself runs on
  // options.threads threads.
  ScanLabels Label(const PointCloud& scan_in_lidar) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Makes glibc keep freed memory instead of returning large blocks to the
// system: every forward pass allocates its activations again, and fresh pages
// cost ~1.8 ms per MB here (a 4× slowdown measured in
// ../shared/notes/segmentation-on-cpu.md). Process-wide; called once by the
// segmenter and the trainer.
void TuneAllocatorForNetworks();

}  // namespace forestinv::segment
