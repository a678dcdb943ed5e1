#include "forestinv/trees/circle_fit.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "forestinv/trees/algebraic_circle.hpp"
#include "forestinv/trees/circle_bias.hpp"
#include "forestinv/trees/ransac_circle.hpp"
#include "forestinv/trees/robust_loss.hpp"

namespace forestinv::trees {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The residual of one point is its signed distance to the circle,
// |p − c| − r, and not the algebraic |p − c|² − r² that Kåsa-type fits
// minimise: the algebraic one is the distance times (|p − c| + r), so it
// weights points by how far they are from the centre and its minimum drifts
// when only part of the circle is seen — the usual case for a stem scanned
// from one side. The geometric distance treats every point alike, and its
// squares sum to exactly what we report as the RMSE. The radius is a free
// parameter rather than r = m² (as in Ceres' circle_fit example) because the
// algebraic start is already a circle of the right size: the solver never
// wanders near r = 0, and the derivatives stay the plain ones below.
class DistanceToCircle final : public ceres::SizedCostFunction<1, 2, 1> {
 public:
  explicit DistanceToCircle(const Eigen::Vector2d& p) : p_(p) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Vector2d d = p_ - Eigen::Vector2d(parameters[0][0], parameters[0][1]);
    const double dist = d.norm();
    residuals[0] = dist - parameters[1][0];
    if (jacobians != nullptr) {
      // ∂|p − c|/∂c = −(p − c)/|p − c|: undefined only for a point exactly at
      // the centre, which cannot be on a stem surface; give it no pull.
      if (jacobians[0] != nullptr) {
        const Eigen::Vector2d u = dist > 0 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d::Zero();
        jacobians[0][0] = -u.x();
        jacobians[0][1] = -u.y();
      }
      if (jacobians[1] != nullptr) jacobians[1][0] = -1.0;
    }
    return true;
  }

 private:
  Eigen::Vector2d p_;
};

std::vector<Eigen::Vector2d> Subset(const std::vector<Eigen::Vector2d>& points_m,
                                    const std::vector<int>& idx) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(points_m[static_cast<size_t>(i)]);
  return out;
}

// Fills the quality figures of `fit` from the points within the inlier threshold.
void Describe(const std::vector<Eigen::Vector2d>& points_m, double threshold_m, CircleFit* fit) {
  const std::vector<int> idx = CircleInliers(points_m, fit->centre_m, fit->radius_m, threshold_m);
  const std::vector<Eigen::Vector2d> inliers = Subset(points_m, idx);
  fit->num_points = static_cast<int>(points_m.size());
  fit->num_inliers = static_cast<int>(inliers.size());
  fit->rmse_m = CircleRmse(inliers, fit->centre_m, fit->radius_m);
  fit->arc_coverage_deg = ArcCoverageDeg(inliers, fit->centre_m);
}

}  // namespace

double ArcCoverageDeg(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m) {
  if (points_m.size() < 2) return 0;
  std::vector<double> angles;
  angles.reserve(points_m.size());
  for (const auto& p : points_m) angles.push_back(std::atan2(p.y() - centre_m.y(), p.x() - centre_m.x()));
  std::sort(angles.begin(), angles.end());
  // The gap across ±π closes the circle.
  double largest_gap = angles.front() + 2 * kPi - angles.back();
  for (size_t i = 1; i < angles.size(); ++i) largest_gap = std::max(largest_gap, angles[i] - angles[i - 1]);
  return 360.0 - largest_gap * 180.0 / kPi;
}

double CircleRmse(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                  double radius_m) {
  if (points_m.empty()) return 0;
  double sum = 0;
  for (const auto& p : points_m) {
    const double d = (p - centre_m).norm() - radius_m;
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(points_m.size()));
}

CircleFit RefineCircleGeometric(const std::vector<Eigen::Vector2d>& points_m, const CircleFit& start,
                                const config::FitDbhOptions& options) {
  CircleFit fit = start;
  fit.converged = false;
  fit.num_points = static_cast<int>(points_m.size());
  std::unique_ptr<ceres::LossFunction> loss =
      MakeRobustLoss(options.robust_loss, options.robust_loss_scale_m);
  if (points_m.size() < 3) return fit;
  double centre[2] = {start.centre_m.x(), start.centre_m.y()};
  double radius = start.radius_m;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (const auto& p : points_m) {
    problem.AddResidualBlock(new DistanceToCircle(p), loss.get(), centre, &radius);
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_solver_iterations;
  solver_options.num_threads = 1;  // stems run in parallel; one solve is tiny
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  // Sub-millimetre answers on 0.1–1 m circles: tighter than Ceres' defaults.
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  fit.centre_m = Eigen::Vector2d(centre[0], centre[1]);
  fit.radius_m = radius;
  fit.converged = summary.termination_type == ceres::CONVERGENCE && std::isfinite(radius) && radius > 0 &&
                  fit.centre_m.allFinite();
  Describe(points_m, options.ransac_threshold_m, &fit);
  return fit;
}

CircleFit FitCircleAlgebraicRobust(const std::vector<Eigen::Vector2d>& points_m,
                                   const config::FitDbhOptions& options, uint64_t seed) {
  CircleFit fit;
  fit.num_points = static_cast<int>(points_m.size());
  if (fit.num_points < options.min_points) return fit;
  const RansacCircle ransac = FindCircleRansac(points_m, options, seed);
  if (!ransac.found || static_cast<int>(ransac.inliers.size()) < options.min_points) return fit;
  CircleFit taubin = FitCircleTaubin(Subset(points_m, ransac.inliers));
  if (!taubin.converged) return fit;
  const std::vector<Eigen::Vector2d> inliers =
      Subset(points_m, CircleInliers(points_m, taubin.centre_m, taubin.radius_m, options.ransac_threshold_m));
  if (static_cast<int>(inliers.size()) < options.min_points) return fit;
  taubin = FitCircleTaubin(inliers);
  if (!taubin.converged || taubin.radius_m < options.min_radius_m || taubin.radius_m > options.max_radius_m) {
    return fit;
  }
  Describe(points_m, options.ransac_threshold_m, &taubin);
  return taubin;
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points_m, const config::FitDbhOptions& options,
                    uint64_t seed) {
  CircleFit fit;
  fit.num_points = static_cast<int>(points_m.size());
  if (fit.num_points < options.min_points) return fit;
  const RansacCircle ransac = FindCircleRansac(points_m, options, seed);
  if (!ransac.found || static_cast<int>(ransac.inliers.size()) < options.min_points) return fit;
  // Start from Taubin on the RANSAC inliers (the three-point circle itself is
  // only as good as its three points), falling back to it when Taubin fails.
  std::vector<Eigen::Vector2d> inliers = Subset(points_m, ransac.inliers);
  CircleFit start = FitCircleTaubin(inliers);
  if (!start.converged) {
    start.centre_m = ransac.centre_m;
    start.radius_m = ransac.radius_m;
  }
  // Refine, re-select the inliers around the refined circle (RANSAC's circle
  // and threshold may have clipped or admitted the wrong edge points), refine again.
  CircleFit refined = RefineCircleGeometric(inliers, start, options);
  if (!refined.converged) {
    fit.centre_m = refined.centre_m;
    fit.radius_m = refined.radius_m;
    return fit;
  }
  inliers = Subset(points_m,
                   CircleInliers(points_m, refined.centre_m, refined.radius_m, options.ransac_threshold_m));
  if (static_cast<int>(inliers.size()) < options.min_points) return fit;
  refined = RefineCircleGeometric(inliers, refined, options);
  if (!refined.converged || refined.radius_m < options.min_radius_m ||
      refined.radius_m > options.max_radius_m) {
    refined.converged = false;
    refined.num_points = fit.num_points;
    return refined;
  }
  if (options.correct_radius_bias && static_cast<int>(inliers.size()) > 3) {
    const CircleBias bias = EstimateCircleBias(inliers, refined.centre_m, refined.radius_m,
                                               options.noise_model, options.ransac_threshold_m);
    if (bias.valid) {
      refined.centre_m -= bias.centre_m;
      refined.radius_m -= bias.radius_m;
    }
  }
  // The quality figures always refer to every offered point, not the subset refined last.
  Describe(points_m, options.ransac_threshold_m, &refined);
  return refined;
}

}  // namespace forestinv::trees
