#pragma once
// Closed-form (algebraic) circle fits: the start of the geometric refinement.
// Both minimise the algebraic distance A·(x² + y²) + B·x + C·y + D of the
// points, under different normalisations of (A, B, C, D):
//   Kåsa (1976): A = 1. Cheap, but it weights each point by its distance
//     from the centre, so on a partial arc it shrinks the circle towards the
//     chord — a strong, systematic underestimate of the radius.
//   Taubin (1991): the mean squared gradient of the algebraic distance is 1,
//     which makes it a first-order approximation of the geometric distance:
//     its radius bias on partial arcs is small (σ²/R, Al-Sharadqah & Chernov 2009).
#include <Eigen/Core>
#include <vector>

#include "forestinv/trees/circle_fit.hpp"

namespace forestinv::trees {

// Taubin's fit. converged is false for fewer than three points or (nearly)
// collinear ones; rmse_m, arc_coverage_deg and num_points describe the result
// on all points (num_inliers = num_points: there is no inlier selection).
CircleFit FitCircleTaubin(const std::vector<Eigen::Vector2d>& points_m);

// Kåsa's fit, kept for comparison (tests show its partial-arc bias).
CircleFit FitCircleKasa(const std::vector<Eigen::Vector2d>& points_m);

}  // namespace forestinv::trees
