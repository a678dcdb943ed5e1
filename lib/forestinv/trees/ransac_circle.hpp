#pragma once
// RANSAC for one stem slice: circles through three random points, scored by
// the MSAC cost Σ min(d², T²) (d = distance to the circle, T the inlier
// threshold), which ranks equal inlier counts by how tightly they fit. It
// rejects what a least-squares fit cannot: branches and understory crossing
// the slice, and mixed returns behind the stem's silhouette edges.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/config/fit_dbh_options.hpp"

namespace forestinv::trees {

struct RansacCircle {
  bool found = false;  // a hypothesis within the radius limits with ≥ 3 inliers
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0;
  std::vector<int> inliers;  // indices into the points, ascending
  int hypotheses = 0;        // hypotheses drawn before stopping
};

// Draws at most options.ransac_iterations hypotheses, fewer once the best
// inlier share reaches options.ransac_confidence. Deterministic in `seed`
// (its own generator, so the result does not depend on the standard
// library's distributions or on other threads).
RansacCircle FindCircleRansac(const std::vector<Eigen::Vector2d>& points_m,
                              const config::FitDbhOptions& options, uint64_t seed);

// The circle through three points; false when they are (nearly) collinear.
bool CircleThroughThreePoints(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                              Eigen::Vector2d* centre_m, double* radius_m);

// Indices of the points within threshold_m of the circle, ascending.
std::vector<int> CircleInliers(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                               double radius_m, double threshold_m);

}  // namespace forestinv::trees
