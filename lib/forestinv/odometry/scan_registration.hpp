#pragma once
// Scan-to-map registration as the measurement update of an iterated
// error-state Kalman filter (Xu et al., "FAST-LIO2: Fast Direct LiDAR-inertial
// Odometry", T-RO 2022, §IV-C): each scan point, placed in the world with the
// current estimate, is matched to the plane through its nearest map points,
// and the point-to-plane distances are the measurements. Each iteration
// solves the MAP problem linearised at the current estimate,
//   min_δ  ‖(x_j ⊞ δ) ⊟ x̂‖²_P⁻¹ + Σ_i r_i(x_j ⊞ δ)² / σ²,
// whose normal equations are (P⁻¹ + HᵀH/σ²) δ = −Hᵀr/σ² − P⁻¹ (x_j ⊟ x̂)
// (the x_j ⊟ x̂ term is what makes the iterations a Gauss–Newton on the
// posterior, not repeated updates of the prior). Planes are re-found every
// iteration; the posterior covariance is (P⁻¹ + HᵀH/σ²)⁻¹ at the final estimate.
#include <Eigen/Core>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/odometry/ikd_tree.hpp"
#include "forestinv/odometry/tiled_map.hpp"
#include "forestinv/odometry/imu_propagation.hpp"

namespace forestinv::odometry {

struct RegistrationResult {
  int iterations = 0;
  bool converged = false;
  size_t num_points = 0;   // scan points offered
  size_t num_inliers = 0;  // matched to a plane and within max_residual_m, last iteration
  double rms_residual_m = 0;  // of the inliers, last iteration
  // Smallest eigenvalue of the 6×6 pose information HᵀH/σ² (position in m,
  // rotation in rad): small when the geometry leaves a direction unobserved
  // (open ground: horizontal translation; a corridor: along it).
  double degeneracy = 0;
  // Its eigenvector (δp, δθ): the direction the scan constrains least.
  Eigen::Matrix<double, 6, 1> degenerate_direction = Eigen::Matrix<double, 6, 1>::Zero();
};

// A plane through points: unit normal n and offset d with n·x + d = 0.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;
  double thickness_m = 0;  // largest distance of a fitted point from it
  // How two-dimensional the points are: the ratio of their second to their
  // largest principal spread (standard deviations; 0 for collinear points, 1
  // for an isotropic patch). A "plane" through points strung along one line
  // (a spinning LiDAR's ring on the ground) has its normal free about that line.
  double spread = 0;
};
// Least-squares plane (smallest principal axis of the points' scatter); false
// for fewer than 3 points or collinear ones.
bool FitPlane(const std::vector<IkdNeighbour>& points, Plane* plane);

// Each scan point's nearest map points from the registration's last search:
// point i's are points[i*k .. i*k + count[i]).
struct MapNeighbours {
  size_t k = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<uint8_t> count;
};

// Updates state and covariance with the scan (points in the body frame at the
// state's time). Parallel over points; the sums are accumulated in point
// order, so the result does not depend on the thread count. `nearest`, when
// given, receives the neighbours found (for the map update: a point whose
// voxel already holds a more central neighbour need not be offered to it).
RegistrationResult RegisterScan(const std::vector<Eigen::Vector3d>& points_body, const IkdTree& map,
                                const config::OdometryOptions& options, NavState* state,
                                Covariance15* covariance, MapNeighbours* nearest = nullptr);
// The same against a tiled map (the odometry's).
RegistrationResult RegisterScan(const std::vector<Eigen::Vector3d>& points_body, const TiledMap& map,
                                const config::OdometryOptions& options, NavState* state,
                                Covariance15* covariance, MapNeighbours* nearest = nullptr);

}  // namespace forestinv::odometry
