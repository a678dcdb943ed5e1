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
#include <string>
#include <vector>

namespace forestinv::trees {

struct CircleBias {
  bool valid = false;  // false when M is singular (fewer than three distinct directions)
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0;
};

// E[Δ₂] at the fitted circle for isotropic noise of variance sigma2_m2 per
// coordinate (estimate it from the residuals: Σ f_i² / (n − 3)).
CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, double sigma2_m2);

// The same for any per-point noise covariance Σ_i (2×2, slice plane). With
// e_i = u_iᵀε_i and τ_i = t_iᵀε_i now correlated (LiDAR range noise lies
// along the ray, which at the edge of the visible arc is neither radial nor
// tangential), two more terms appear: E[q_i] gains −2·s_i·t_iᵀ(M⁻¹g_i)_c
// (s_i = u_iᵀΣ_i t_i, g_i = (u_i, 1)), and the tilt of ∂f/∂c by the
// tangential offset no longer averages out:
//   E[Δ₂] = M⁻¹ Σ_i [ E[q_i]·g_i + E[f_i⁽¹⁾ w_i]/r · (t_i, 0) ],
//   E[q_i] = (t_iᵀΣ_i t_i − 2 s_i t_iᵀ(M⁻¹g_i)_c + t_iᵀ K_cc t_i) / (2r),
//   E[f_i⁽¹⁾ w_i] = s_i − v_i t_iᵀ(M⁻¹g_i)_c − s_i g_iᵀM⁻¹g_i + g_iᵀ K_{·c} t_i,
// with v_i = u_iᵀΣ_i u_i and K = M⁻¹(Σ v_j g_j g_jᵀ)M⁻¹ the covariance of the
// first-order error. Range noise seen from one side makes the fit too
// small — about −1.7 mm of radius on a 13 cm stem with 1 cm noise — and this
// is the term that says so. `noise_cov_m2` has one matrix per point.
CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, const std::vector<Eigen::Matrix2d>& noise_cov_m2);

// The noise a slice's residuals show, for the bias correction. Model
// "isotropic": Σ_i = b·I. Model "range": LiDAR range noise lies along the line
// of sight, which for a slice seen from one side is roughly the direction its
// arc faces (f = Σu_i normalised), plus isotropic noise (registration, bark):
// Σ_i = a·f fᵀ + b·I. Its radial variance u_iᵀΣ_i u_i = a·c_i² + b
// (c_i = f·u_i) is what the squared residuals measure — range noise seen from
// one side shows as residuals growing towards the arc's middle, isotropic
// noise as residuals that do not — so a and b come from least squares on
// the squared residuals (with the leverage of each point allowed for: the
// fit absorbs noise at an arc's ends), pooled over slices where several
// share one stem's view (one short arc determines them poorly).
struct SliceNoise {
  Eigen::Vector2d facing = Eigen::Vector2d::Zero();  // f, unit ("range" model)
  double one_sided = 0;         // 1 up to 240° of arc, 0 from 330° (seen from all round), linear between
  double mean_c2 = 0;           // mean of (f·u_i)²
  std::vector<double> res2;     // per point: squared residual to the circle
  std::vector<double> x_range;  // per point: E[res²] per unit of a
  std::vector<double> x_isotropic;  // per point: E[res²] per unit of b
};
SliceNoise MeasureSliceNoise(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                             double radius_m, const std::string& noise_model);

// (a, b) ≥ 0 from the slices' samples together. The points are inliers,
// |res| ≤ inlier_threshold_m (0: no cut), which trims the noise's tails: the
// fit allows for the variance that cut removes.
Eigen::Vector2d FitNoiseVariances(const std::vector<const SliceNoise*>& slices, double inlier_threshold_m);

// The bias of one slice's circle with Σ = a·f fᵀ + b·I (the a part turned
// isotropic as the arc closes).
CircleBias BiasUnderNoise(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                          double radius_m, const SliceNoise& noise, const Eigen::Vector2d& variances_m2);

// All three for one slice on its own.
CircleBias EstimateCircleBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                              double radius_m, const std::string& noise_model, double inlier_threshold_m);

}  // namespace forestinv::trees
