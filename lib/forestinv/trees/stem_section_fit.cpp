#include "forestinv/trees/stem_section_fit.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

#include "forestinv/trees/circle_bias.hpp"
#include "forestinv/trees/robust_loss.hpp"

namespace forestinv::trees {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Steps of the perimeter integral: the integrand is smooth and periodic, so
// the trapezoidal rule converges geometrically; 720 is far below 1 µm.
constexpr int kGirthSteps = 720;

// The residual is the radial distance |p − c| − ρ(θ) from the section curve
// along the ray from the centre, not the normal distance: the curve's slope
// ρ'/ρ is 2·|h|/r ≈ 0.1 at most, so the two differ by under 0.5 %, and the
// radial form keeps the circle fit's residual (h = 0) exactly. cos 2θ and
// sin 2θ come from the components directly ((x² − y²)/d², 2xy/d²) rather
// than from atan2, which keeps the derivatives smooth everywhere.
struct SectionResidual {
  Eigen::Vector2d p;
  template <class T>
  bool operator()(const T* centre, const T* radius, const T* harmonic, T* residual) const {
    const T dx = T(p.x()) - centre[0], dy = T(p.y()) - centre[1];
    const T d2 = dx * dx + dy * dy;
    const T d = sqrt(d2);
    const T c2 = (dx * dx - dy * dy) / d2, s2 = T(2.0) * dx * dy / d2;
    residual[0] = d - (radius[0] + harmonic[0] * c2 + harmonic[1] * s2);
    return true;
  }
};

// The harmonic's Gaussian prior, h ~ N(0, τ²·I), in the data's units: with
// the data residuals' scale σ, the cost Σ res²/σ² + |h|²/τ² becomes
// Σ res² + |h·σ/τ|² when multiplied through by σ².
struct HarmonicPrior {
  double weight;  // σ/τ
  template <class T>
  bool operator()(const T* harmonic, T* residual) const {
    residual[0] = T(weight) * harmonic[0];
    residual[1] = T(weight) * harmonic[1];
    return true;
  }
};

double Harmonic(const Eigen::Vector2d& d, const Eigen::Vector2d& h) {
  const double d2 = d.squaredNorm();
  return h.x() * (d.x() * d.x() - d.y() * d.y()) / d2 + h.y() * 2.0 * d.x() * d.y() / d2;
}

}  // namespace

double SectionGirthM(double radius_m, const Eigen::Vector2d& harmonic_m) {
  double sum = 0;
  for (int i = 0; i < kGirthSteps; ++i) {
    const double t = 2 * kPi * i / kGirthSteps;
    const double rho = radius_m + harmonic_m.x() * std::cos(2 * t) + harmonic_m.y() * std::sin(2 * t);
    const double drho = -2 * harmonic_m.x() * std::sin(2 * t) + 2 * harmonic_m.y() * std::cos(2 * t);
    sum += std::sqrt(rho * rho + drho * drho);
  }
  return sum * 2 * kPi / kGirthSteps;
}

double SectionEllipticity(double radius_m, const Eigen::Vector2d& harmonic_m) {
  const double h = harmonic_m.norm();
  return radius_m + h > 0 ? 2 * h / (radius_m + h) : 0.0;
}

SectionFit FitStemSection(const std::vector<SectionSlice>& slices, const config::FitDbhOptions& options) {
  SectionFit fit;
  if (slices.empty()) return fit;
  std::unique_ptr<ceres::LossFunction> loss =
      MakeRobustLoss(options.robust_loss, options.robust_loss_scale_m);
  const size_t k = slices.size();
  std::vector<double> centres(2 * k), radii(k);
  double harmonic[2] = {0, 0};
  double sum_r = 0, sum_sq = 0;
  size_t n = 0;
  for (size_t s = 0; s < k; ++s) {
    centres[2 * s] = slices[s].circle.centre_m.x();
    centres[2 * s + 1] = slices[s].circle.centre_m.y();
    radii[s] = slices[s].circle.radius_m;
    sum_r += radii[s];
    sum_sq +=
        slices[s].circle.rmse_m * slices[s].circle.rmse_m * static_cast<double>(slices[s].inliers_m.size());
    n += slices[s].inliers_m.size();
  }
  if (n < 5) return fit;
  const double sigma = std::max(1e-4, std::sqrt(sum_sq / static_cast<double>(n)));
  const double tau = options.ellipse_prior_fraction * sum_r / static_cast<double>(k);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (size_t s = 0; s < k; ++s) {
    for (const auto& p : slices[s].inliers_m) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<SectionResidual, 1, 2, 1, 2>(new SectionResidual{p}), loss.get(),
          &centres[2 * s], &radii[s], harmonic);
    }
  }
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<HarmonicPrior, 2, 2>(new HarmonicPrior{sigma / tau}), nullptr,
      harmonic);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_solver_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.harmonic_m = Eigen::Vector2d(harmonic[0], harmonic[1]);
  // Each slice with the fitted harmonic taken out is a circle plus noise: its
  // second-order bias is the circle's (circle_bias.hpp), with one noise model
  // for the whole stem — the slices share its view, and one short arc alone
  // determines the model poorly.
  double res_sq = 0;
  std::vector<std::vector<Eigen::Vector2d>> round(k);
  std::vector<SliceNoise> noise(k);
  std::vector<const SliceNoise*> noise_ptr;
  for (size_t s = 0; s < k; ++s) {
    const Eigen::Vector2d centre(centres[2 * s], centres[2 * s + 1]);
    round[s].reserve(slices[s].inliers_m.size());
    for (const auto& p : slices[s].inliers_m) {
      const Eigen::Vector2d d = p - centre;
      const double h = Harmonic(d, fit.harmonic_m);
      res_sq += std::pow(d.norm() - radii[s] - h, 2);
      round[s].push_back(centre + (d.norm() - h) * d.normalized());
    }
    noise[s] = MeasureSliceNoise(round[s], centre, radii[s], options.noise_model);
    noise_ptr.push_back(&noise[s]);
  }
  const Eigen::Vector2d variances = FitNoiseVariances(noise_ptr, options.ransac_threshold_m);
  for (size_t s = 0; s < k; ++s) {
    Eigen::Vector2d centre(centres[2 * s], centres[2 * s + 1]);
    double radius = radii[s];
    if (options.correct_radius_bias && round[s].size() > 3) {
      const CircleBias bias = BiasUnderNoise(round[s], centre, radius, noise[s], variances);
      if (bias.valid) {
        centre -= bias.centre_m;
        radius -= bias.radius_m;
      }
    }
    fit.centres_m.push_back(centre);
    fit.radii_m.push_back(radius);
  }
  fit.rmse_m = std::sqrt(res_sq / static_cast<double>(n));
  fit.converged = fit.converged && fit.harmonic_m.allFinite();
  return fit;
}

}  // namespace forestinv::trees
