#pragma once
// Rigid point-to-plane ICP of one cloud against a map (Chen & Medioni 1992;
// the linearisation of Low, "Linear Least-Squares Optimization for
// Point-to-Plane ICP", 2004), for loop verification: unlike the scan
// registration it has no motion prior, so its result carries its own quality
// — how much of the source found the target's surfaces, how tightly, and
// whether the geometry fixed every direction of the translation.
//
// Each iteration re-finds every source point's plane among its nearest target
// points and takes one Gauss–Newton step on Σ w(r_i) r_i², with Cauchy
// weights w(r) = 1 / (1 + (r/c)²) (iteratively reweighted least squares): a
// point on a surface the target does not have (a moved branch, an unseen side
// of a stem) pulls with a bounded force.
#include <Eigen/Geometry>
#include <vector>

#include "forestinv/odometry/ikd_tree.hpp"

namespace forestinv::odometry {

struct PointToPlaneOptions {
  int max_iterations = 30;
  int plane_neighbours = 5;
  double plane_max_neighbour_distance_m = 1.0;
  double plane_max_thickness_m = 0.1;
  // Residuals beyond this are ignored (m): the basin of the first iterations.
  double max_residual_m = 0.5;
  // Cauchy scale (m) and the final inlier gate (m).
  double inlier_distance_m = 0.1;
  // Stop below these updates (m, rad).
  double converge_translation_m = 1e-4;
  double converge_rotation_rad = 1e-5;
  // Planes are searched again only once the pose has moved a source point by
  // more than this since they were found (m; translation + rotation × the
  // farthest point's distance). Nearer, a point's nearest target points are
  // the same ones: iterations after the first cost no kNN once converging.
  // 0 searches every iteration.
  double research_distance_m = 0.01;
};

struct PointToPlaneResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  int iterations = 0;
  bool converged = false;
  size_t num_points = 0;   // source points
  size_t num_inliers = 0;  // within inlier_distance_m of a target plane at the end
  double inlier_fraction = 0;
  double rms_m = 0;  // of the inliers
  // Smallest eigenvalue of Σ n nᵀ / inliers over the inliers' plane normals:
  // how well the weakest translation direction is pinned (1/3 when the
  // normals point every way equally, 0 when a direction is free — a
  // corridor, a flat field).
  double min_constraint = 0;
};

// Registers `source` (any frame) to the points in `target`, starting from
// `guess` (target_from_source). Parallel over points, sums in point order: the
// same result on any thread count.
PointToPlaneResult RegisterPointToPlane(const std::vector<Eigen::Vector3f>& source, const IkdTree& target,
                                        const Eigen::Isometry3d& guess, const PointToPlaneOptions& options);

}  // namespace forestinv::odometry
