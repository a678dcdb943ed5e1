#pragma once
// The second-order bias of the geometric (least-squares distance) circle fit,
// so that it can be subtracted. Derivation (isotropic noise σ on each point;
// u_i, t_i the radial and tangential unit vectors of point i about the
// centre; θ = (c, r); J_i = ∂(|p_i − c| − r)/∂θ = −(u_i, 1); M = Σ J_i J_iᵀ):
//   the residual of a noisy point is, to second order,
//   e_i − u_i·Δc − Δr + (τ_i − t_i·Δc)²/(2r)   (e_i, τ_i its radial and
//   tangential noise). Solving Σ f_i ∇f_i = 0 order by order, the first-order
//   error Δ₁ = −M⁻¹ Σ e_i J_i has zero mean; the second-order error has mean
//   E[Δ₂] = M⁻¹ Σ_i (σ²/(2r))·(1 + t_iᵀ C t_i)·(u_i, 1),   C = (M⁻¹)_cc,
//   because tangential noise, and the centre's own uncertainty C along t_i,
//   can only lengthen |p − c|. (The cross term E[f_i⁽¹⁾ ∂J_i] vanishes: the
//   first-order residuals are uncorrelated with Δ₁.)
// On a full circle this is the radius bias σ²/(2r)·(1 + 2/n), the "essential
// bias" of Al-Sharadqah & Chernov (2009); on a partial arc C grows and so does
// the bias, which is why a correction by σ²/(2r) alone leaves ~1 mm on a
// noisy 120° arc of a thin stem.
#include <Eigen/Core>
#include <vector>

namespace forestinv::trees {

struct CircleBias {
  bool valid = false;  // false when M is singular (fewer than three distinct directions)
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0;
};

// E[Δ₂] at the fitted circle for noise variance sigma2_m2 (estimate it from
// the residuals: Σ f_i² / (n − 3)).
CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, double sigma2_m2);

}  // namespace forestinv::trees
