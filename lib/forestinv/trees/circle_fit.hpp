#pragma once
// Robust circle fitting for stem slices (2-D points in the slice plane):
//   1. RANSAC over three-point circles rejects branches, understory and the
//      mixed "ghost" returns at a stem's silhouette edges (ransac_circle.hpp);
//   2. Taubin's algebraic fit of the RANSAC inliers gives the start
//      (algebraic_circle.hpp) — unlike Kåsa's it is not pulled small on
//      partial arcs;
//   3. geometric least squares in Ceres, residual |p − c| − r under a robust
//      loss, refines it; inliers are re-selected around the refined circle and
//      the refinement repeated once;
//   4. the least-squares circle's second-order bias under the configured
//      noise model is subtracted (circle_bias.hpp; correct_radius_bias).
// Every result says how good it is: converged, rmse_m, arc_coverage_deg, num_inliers.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"

namespace forestinv::trees {

struct CircleFit {
  bool converged = false;                              // a circle was found and the solver converged
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();  // in the slice plane's coordinates
  double radius_m = 0;
  double rmse_m = 0;            // RMS distance of the inliers to the circle
  double arc_coverage_deg = 0;  // angle spanned by the inliers: 360° − the largest empty angular gap
  int num_points = 0;           // points offered to the fit
  int num_inliers = 0;          // points within the inlier threshold of the final circle
};

// Geometric least-squares refinement of `start` on all of `points_m` (no inlier
// selection). rmse_m, arc_coverage_deg and num_inliers (points within
// options.ransac_threshold_m) describe the refined circle. Throws Error when
// options.robust_loss is unknown.
CircleFit RefineCircleGeometric(const std::vector<Eigen::Vector2d>& points_m, const CircleFit& start,
                                const config::FitDbhOptions& options);

// The full robust fit: RANSAC, Taubin start, geometric refinement. The same
// points and seed always give the same result. converged is false when there
// are fewer than options.min_points points or inliers, no hypothesis within
// the radius limits, or the solver fails.
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points_m, const config::FitDbhOptions& options,
                    uint64_t seed);

// Steps 1–2 only, with the inliers re-selected around the Taubin circle and
// Taubin repeated: no Ceres, no bias correction. A centre good to a fraction
// of the noise at a fraction of the cost — what the stem-axis slices need;
// the DBH slices get FitCircle.
CircleFit FitCircleAlgebraicRobust(const std::vector<Eigen::Vector2d>& points_m,
                                   const config::FitDbhOptions& options, uint64_t seed);

// Angle (deg) spanned by the points around `centre_m`: 360° minus the largest
// angular gap between consecutive points. 0 for fewer than two points.
double ArcCoverageDeg(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m);

// RMS of |p − c| − r over the points; 0 when empty.
double CircleRmse(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                  double radius_m);

}  // namespace forestinv::trees
