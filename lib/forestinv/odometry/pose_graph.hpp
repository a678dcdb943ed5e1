#pragma once
// Keyframe pose graph (Ceres): nodes are keyframe poses (world_from_body);
// edges are relative-pose measurements — consecutive keyframes from the
// odometry, loop closures from registration — and unary gravity factors that
// hold each keyframe's roll and pitch to the filter's (the IMU makes them
// absolute; only position and yaw drift). The first pose is fixed: it is the
// map frame.
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "forestinv/odometry/gnss.hpp"

namespace forestinv::odometry {

struct PoseGraphEdge {
  size_t from = 0, to = 0;
  Eigen::Isometry3d from_T_to = Eigen::Isometry3d::Identity();  // measured from_from_to
  double sigma_m = 0.01;    // isotropic 1-sigma of the translation
  double sigma_rad = 1e-3;  // ... and of the rotation
  // > 0: Cauchy loss with this scale on the whitened squared residual (a loop
  // constraint that may be wrong); 0: plain least squares.
  double cauchy_scale = 0;
};

// GNSS fixes as factors on the keyframes they are attached to, through a free
// enu_from_map transform (yaw + translation when levelled; the first pose
// stays the map frame's anchor).
struct PoseGraphGnss {
  std::vector<GnssObservation> observations;  // with the sigma to use in the graph
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();  // starting value
  bool levelled = true;
  double cauchy_scale = 9.0;  // on the whitened squared residual
};

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();  // with GNSS factors
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
};

// Optimises from `initial`; gravity_sigma_rad > 0 adds a roll/pitch factor on
// every pose holding its body-frame "up" to the one in `initial`.
// `gnss` (may be null) adds the fixes. Single-threaded: the same result every run.
PoseGraphResult OptimisePoseGraph(const std::vector<Eigen::Isometry3d>& initial,
                                  const std::vector<PoseGraphEdge>& edges, double gravity_sigma_rad,
                                  const PoseGraphGnss* gnss = nullptr);

}  // namespace forestinv::odometry
