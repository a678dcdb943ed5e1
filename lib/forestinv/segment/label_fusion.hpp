#pragma once
// Fusion of per-scan labels into the map (the segment stage with the
// network): every labelled scan point, placed in the map frame with the
// odometry pose at its own time, votes for its class in its voxel, weighted
// by the network's confidence and by range (a far point's footprint is wide
// and its label less sure: w = confidence / (1 + (range / range_scale)²)).
// A map point takes the class with the most weight in its voxel, or, when no
// scan point fell there, in the 26 voxels around it.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "forestinv/core/semantic_class.hpp"

namespace forestinv::segment {

struct LabelFusionOptions {
  double voxel_m = 0.08;        // side of the voting voxels (m)
  double range_scale_m = 15.0;  // range at which a vote counts half (m)
};

class LabelFusion {
 public:
  // Throws Error when an option is not > 0.
  explicit LabelFusion(const LabelFusionOptions& options);

  // One scan's points in the map frame with their labels (SemanticClass),
  // confidences (0..1) and ranges from the sensor (m); all the same length.
  void AddScan(const std::vector<Eigen::Vector3d>& points_in_map, const std::vector<uint8_t>& label,
               const std::vector<float>& confidence, const std::vector<float>& range_m);

  size_t voxels() const { return votes_.size(); }

  // The fused label of each map point; `unvoted` counts points with no vote
  // in or around their voxel (labelled other). Parallel, deterministic.
  std::vector<uint8_t> Labels(const std::vector<Eigen::Vector3d>& map_points, size_t* unvoted) const;

 private:
  using Votes = std::array<float, kNumSemanticClasses>;
  int64_t Key(const Eigen::Vector3d& p) const;
  static int64_t Pack(int64_t x, int64_t y, int64_t z);

  LabelFusionOptions options_;
  std::unordered_map<int64_t, Votes> votes_;
};

}  // namespace forestinv::segment
