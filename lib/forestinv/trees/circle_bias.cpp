#include "forestinv/trees/circle_bias.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "forestinv/trees/circle_fit.hpp"

namespace forestinv::trees {

namespace {

// The range-noise model's line of sight: one direction for arcs up to
// kOneSidedToDeg (a single pass sees at most about 240° of a stem), isotropic
// from kIsotropicFromDeg (seen from all round), blended between.
constexpr double kOneSidedToDeg = 240.0;
constexpr double kIsotropicFromDeg = 330.0;
constexpr double kPi = 3.14159265358979323846;

}  // namespace

CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, const std::vector<Eigen::Matrix2d>& noise_cov_m2) {
  CircleBias bias;
  if (points_m.size() < 3 || points_m.size() != noise_cov_m2.size() || !(radius_m > 0)) return bias;
  // Per point: g = −J = (u, 1), and the noise's radial variance v = uᵀΣu,
  // tangential variance w = tᵀΣt and radial-tangential covariance s = uᵀΣt.
  struct Term {
    Eigen::Vector3d g;
    Eigen::Vector2d t;
    double v, w, s;
  };
  std::vector<Term> terms;
  terms.reserve(points_m.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d vgg = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < points_m.size(); ++i) {
    const Eigen::Vector2d d = points_m[i] - centre_m;
    const double len = d.norm();
    if (!(len > 0)) continue;
    const Eigen::Vector2d u = d / len, t(-u.y(), u.x());
    const Eigen::Matrix2d& cov = noise_cov_m2[i];
    Term term{Eigen::Vector3d(u.x(), u.y(), 1.0), t, u.dot(cov * u), t.dot(cov * t), u.dot(cov * t)};
    m.noalias() += term.g * term.g.transpose();
    vgg.noalias() += term.v * term.g * term.g.transpose();
    terms.push_back(term);
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible()) return bias;
  const Eigen::Matrix3d m_inv = lu.inverse();
  const Eigen::Matrix3d k = m_inv * vgg * m_inv;  // Cov(Δ₁)
  const Eigen::Matrix2d k_cc = k.topLeftCorner<2, 2>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Term& x : terms) {
    const Eigen::Vector3d mg = m_inv * x.g;
    const double t_mg = x.t.dot(mg.head<2>());
    // E[q_i]: the squared tangential offset from the fitted centre, over 2r.
    const double q = (x.w - 2.0 * x.s * t_mg + x.t.dot(k_cc * x.t)) / (2.0 * radius_m);
    // E[f⁽¹⁾ w_t]: first-order residual times the tangential offset that tilts ∂f/∂c.
    const double fw = x.s - x.v * t_mg - x.s * x.g.dot(mg) + x.g.dot(k.leftCols<2>() * x.t);
    sum += q * x.g + (fw / radius_m) * Eigen::Vector3d(x.t.x(), x.t.y(), 0.0);
  }
  const Eigen::Vector3d delta = m_inv * sum;
  if (!delta.allFinite()) return bias;
  bias.valid = true;
  bias.centre_m = delta.head<2>();
  bias.radius_m = delta.z();
  return bias;
}

CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, double sigma2_m2) {
  return GeometricFitBias(
      points_m, centre_m, radius_m,
      std::vector<Eigen::Matrix2d>(points_m.size(), sigma2_m2 * Eigen::Matrix2d::Identity()));
}

SliceNoise MeasureSliceNoise(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                             double radius_m, const std::string& noise_model) {
  SliceNoise noise;
  const size_t n = points_m.size();
  std::vector<Eigen::Vector2d> u(n);
  noise.res2.resize(n);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = points_m[i] - centre_m;
    u[i] = d.normalized();
    noise.res2[i] = std::pow(d.norm() - radius_m, 2);
    noise.facing += u[i];
    const Eigen::Vector3d g(u[i].x(), u[i].y(), 1.0);
    m.noalias() += g * g.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (n < 4 || !lu.isInvertible()) {
    noise.res2.clear();
    return noise;
  }
  const Eigen::Matrix3d m_inv = lu.inverse();
  std::vector<double> c2(n, 0.0);
  if (noise_model == "range" && noise.facing.norm() > 0) {
    const double coverage = ArcCoverageDeg(points_m, centre_m);
    noise.one_sided =
        std::clamp((kIsotropicFromDeg - coverage) / (kIsotropicFromDeg - kOneSidedToDeg), 0.0, 1.0);
    noise.facing.normalize();
    for (size_t i = 0; i < n; ++i) c2[i] = std::pow(noise.facing.dot(u[i]), 2);
  }
  // The fit itself soaks up part of the noise, most at the ends of an arc
  // (their leverage h_ii = g_iᵀM⁻¹g_i is highest): to first order the
  // residuals are (I − H)·e with H the hat matrix, so
  //   E[res_i²] = v_i·(1 − 2h_ii) + Σ_j h_ij² v_j,   v_j = a·c_j² + b,
  // and Σ_j h_ij² v_j = g_iᵀM⁻¹(Σ_j v_j g_j g_jᵀ)M⁻¹g_i. These are the
  // regressors of a and b.
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d g(u[i].x(), u[i].y(), 1.0);
    q.noalias() += c2[i] * g * g.transpose();
  }
  const Eigen::Matrix3d mqm = m_inv * q * m_inv;
  noise.x_range.resize(n);
  noise.x_isotropic.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d g(u[i].x(), u[i].y(), 1.0);
    const double h = g.dot(m_inv * g);
    noise.x_range[i] = c2[i] * (1.0 - 2.0 * h) + g.dot(mqm * g);
    noise.x_isotropic[i] = 1.0 - h;
  }
  noise.mean_c2 = 0;
  for (double c : c2) noise.mean_c2 += c / static_cast<double>(n);
  return noise;
}

Eigen::Vector2d FitNoiseVariances(const std::vector<const SliceNoise*>& slices, double inlier_threshold_m) {
  // res² = a·x_range + b·x_isotropic in least squares, a and b kept ≥ 0.
  // The residuals are those of inliers, |res| ≤ T: a Gaussian of standard
  // deviation s cut at ±T keeps only the share g(T/s) of its variance,
  // g(k) = 1 − 2kφ(k)/(2Φ(k) − 1). So the regressors are scaled by g at
  // each point's own s = √(a·x_range + b·x_isotropic) from the previous
  // round, starting from g = 1; two rounds settle it.
  const auto solve = [&](const Eigen::Vector2d& prior) {
    Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
    Eigen::Vector2d aty = Eigen::Vector2d::Zero();
    for (const SliceNoise* s : slices) {
      for (size_t i = 0; i < s->res2.size(); ++i) {
        Eigen::Vector2d x(s->x_range[i], s->x_isotropic[i]);
        const double var = prior.dot(x);
        if (var > 0 && inlier_threshold_m > 0) {
          const double k = inlier_threshold_m / std::sqrt(var);
          const double phi = std::exp(-0.5 * k * k) / std::sqrt(2 * kPi);
          x *= std::max(0.05, 1.0 - 2.0 * k * phi / std::erf(k / std::sqrt(2.0)));
        }
        ata.noalias() += x * x.transpose();
        aty += x * s->res2[i];
      }
    }
    if (!(ata(1, 1) > 0)) return Eigen::Vector2d(0, 0);
    const double only_b = aty(1) / ata(1, 1);
    if (!(ata(0, 0) > 0) || std::abs(ata.determinant()) <= 1e-12 * ata(0, 0) * ata(1, 1)) {
      return Eigen::Vector2d(0, std::max(0.0, only_b));
    }
    const Eigen::Vector2d ab = ata.inverse() * aty;
    if (ab.x() < 0) return Eigen::Vector2d(0, std::max(0.0, only_b));              // no sign of range noise
    if (ab.y() < 0) return Eigen::Vector2d(std::max(0.0, aty(0) / ata(0, 0)), 0);  // all range noise
    return Eigen::Vector2d(ab);
  };
  Eigen::Vector2d ab = solve(Eigen::Vector2d::Zero());
  for (int round = 0; round < 2; ++round) ab = solve(ab);
  return ab;
}

CircleBias BiasUnderNoise(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                          double radius_m, const SliceNoise& noise, const Eigen::Vector2d& variances_m2) {
  const size_t n = points_m.size();
  if (n < 4) return CircleBias();
  // A stem seen from all round has no one line of sight: the range part
  // turns into isotropic noise of the same mean radial variance.
  const double a = noise.one_sided * variances_m2.x();
  const double b = variances_m2.y() + (1.0 - noise.one_sided) * variances_m2.x() * noise.mean_c2;
  const Eigen::Matrix2d cov = a * noise.facing * noise.facing.transpose() + b * Eigen::Matrix2d::Identity();
  if (!(cov.trace() > 0)) return CircleBias();
  return GeometricFitBias(points_m, centre_m, radius_m, std::vector<Eigen::Matrix2d>(n, cov));
}

CircleBias EstimateCircleBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                              double radius_m, const std::string& noise_model, double inlier_threshold_m) {
  const SliceNoise noise = MeasureSliceNoise(points_m, centre_m, radius_m, noise_model);
  return BiasUnderNoise(points_m, centre_m, radius_m, noise, FitNoiseVariances({&noise}, inlier_threshold_m));
}

}  // namespace forestinv::trees
