#pragma once
// Circles in a horizontal slice of a cluster, for telling one stem from two
// touching ones: a single-circle fit, and a k-circle fit that partitions the
// slice. (The DBH fit proper lives in circle_fit; this is a quick detector.)
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace forestinv::trees {

struct SliceCircle {
  bool valid = false;  // false for fewer than 3 points, collinear points or no finite fit
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0;
  double rms_m = 0;  // RMS of the geometric residuals ‖p − c‖ − r
  size_t num_points = 0;
};

// Kåsa's algebraic fit (linear least squares on x² + y² + Dx + Ey + F = 0),
// refined by a few Gauss–Newton steps on the geometric residual, which removes
// the algebraic fit's pull towards small circles on partial arcs.
// `subset` selects points (all when null).
SliceCircle FitSliceCircle(const std::vector<Eigen::Vector2d>& points,
                           const std::vector<uint32_t>* subset = nullptr);

struct SliceCircles {
  bool valid = false;                // every circle valid (≥ 3 points, not collinear)
  std::vector<SliceCircle> circles;  // k of them
  std::vector<uint8_t> member;       // per point: the index of its circle
  double rms_m = 0;                  // RMS of each point's residual to its own circle
};

// Partitions the slice into k circles (1 ≤ k ≤ 8): k-means on the positions,
// seeded by farthest-point traversal (the point farthest from the centroid,
// then each time the point farthest from the seeds so far, ties to the lower
// index), then alternating "fit each group, give each point to the circle it is
// closest to the rim of" until nothing moves (at most 20 rounds). Deterministic
// for a given point order.
SliceCircles FitSliceCircles(const std::vector<Eigen::Vector2d>& points, int k);

}  // namespace forestinv::trees
