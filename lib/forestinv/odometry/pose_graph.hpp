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

struct PoseGraphResult {
  std::vector<Eigen::Isometry3d> poses;
  bool converged = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
};

// Optimises from `initial`; gravity_sigma_rad > 0 adds a roll/pitch factor on
// every pose holding its body-frame "up" to the one in `initial`.
// Single-threaded: the same result every run.
PoseGraphResult OptimisePoseGraph(const std::vector<Eigen::Isometry3d>& initial,
                                  const std::vector<PoseGraphEdge>& edges, double gravity_sigma_rad);

}  // namespace forestinv::odometry
