#include "forestinv/trees/algebraic_circle.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace forestinv::trees {

namespace {

// The points moved to their mean and scaled to unit RMS distance from it, so
// the moments below are O(1) whatever the stem size or map coordinates (UTM
// eastings would otherwise cost the x² + y² column all its precision).
struct Normalised {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  double scale = 1;  // world metres per normalised unit
  std::vector<Eigen::Vector2d> q;
};

bool Normalise(const std::vector<Eigen::Vector2d>& points_m, Normalised* out) {
  if (points_m.size() < 3) return false;
  for (const auto& p : points_m) out->mean += p;
  out->mean /= static_cast<double>(points_m.size());
  double sum_sq = 0;
  for (const auto& p : points_m) sum_sq += (p - out->mean).squaredNorm();
  out->scale = std::sqrt(sum_sq / static_cast<double>(points_m.size()));
  if (!(out->scale > 0)) return false;
  out->q.reserve(points_m.size());
  for (const auto& p : points_m) out->q.push_back((p - out->mean) / out->scale);
  return true;
}

// Back to world units, with the quality figures every fit reports.
CircleFit Finish(const std::vector<Eigen::Vector2d>& points_m, const Normalised& n,
                 const Eigen::Vector2d& centre_q, double radius_q) {
  CircleFit fit;
  fit.num_points = static_cast<int>(points_m.size());
  if (!std::isfinite(radius_q) || !centre_q.allFinite()) return fit;
  fit.centre_m = n.mean + n.scale * centre_q;
  fit.radius_m = n.scale * radius_q;
  fit.converged = true;
  fit.rmse_m = CircleRmse(points_m, fit.centre_m, fit.radius_m);
  fit.arc_coverage_deg = ArcCoverageDeg(points_m, fit.centre_m);
  fit.num_inliers = fit.num_points;
  return fit;
}

}  // namespace

CircleFit FitCircleTaubin(const std::vector<Eigen::Vector2d>& points_m) {
  Normalised n;
  CircleFit failed;
  failed.num_points = static_cast<int>(points_m.size());
  if (!Normalise(points_m, &n)) return failed;
  // With centred data, minimising mean P² / mean |∇P|² for
  // P = A·z + B·x + C·y + D (z = x² + y²) fixes D = −A·mean(z); what remains
  // is a 3×3 generalised eigenproblem S·η = λ·N·η in η = (A, B, C), with S the
  // covariance of (z − mean z, x, y) and N = diag(4·mean z, 1, 1) from
  // |∇P|² = (2Ax + B)² + (2Ay + C)². N is diagonal and positive, so
  // ξ = N^½·η turns it into the smallest eigenvector of N^-½·S·N^-½.
  double mean_z = 0;
  for (const auto& q : n.q) mean_z += q.squaredNorm();
  mean_z /= static_cast<double>(n.q.size());
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const auto& q : n.q) {
    const Eigen::Vector3d a(q.squaredNorm() - mean_z, q.x(), q.y());
    s.noalias() += a * a.transpose();
  }
  s /= static_cast<double>(n.q.size());
  const Eigen::Vector3d w_inv(1.0 / (2.0 * std::sqrt(mean_z)), 1.0, 1.0);
  const Eigen::Matrix3d k = w_inv.asDiagonal() * s * w_inv.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(k);
  if (eig.info() != Eigen::Success) return failed;
  const Eigen::Vector3d eta = w_inv.asDiagonal() * eig.eigenvectors().col(0);  // ascending eigenvalues
  const double a = eta(0), b = eta(1), c = eta(2);
  // A → 0 is the straight-line limit: the points are collinear (unit-RMS data,
  // so 1e-9 means a radius ~1e9 times the spread of the points).
  if (std::abs(a) < 1e-9) return failed;
  const Eigen::Vector2d centre_q(-b / (2 * a), -c / (2 * a));
  const double radius_q = std::sqrt(centre_q.squaredNorm() + mean_z);
  return Finish(points_m, n, centre_q, radius_q);
}

CircleFit FitCircleKasa(const std::vector<Eigen::Vector2d>& points_m) {
  Normalised n;
  CircleFit failed;
  failed.num_points = static_cast<int>(points_m.size());
  if (!Normalise(points_m, &n)) return failed;
  // Linear least squares for x² + y² + B·x + C·y + D = 0.
  Eigen::MatrixXd design(n.q.size(), 3);
  Eigen::VectorXd rhs(n.q.size());
  for (size_t i = 0; i < n.q.size(); ++i) {
    design.row(static_cast<Eigen::Index>(i)) << n.q[i].x(), n.q[i].y(), 1.0;
    rhs(static_cast<Eigen::Index>(i)) = -n.q[i].squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < 3) return failed;
  const Eigen::Vector3d bcd = qr.solve(rhs);
  const Eigen::Vector2d centre_q(-bcd(0) / 2, -bcd(1) / 2);
  const double r2 = centre_q.squaredNorm() - bcd(2);
  if (!(r2 > 0)) return failed;
  return Finish(points_m, n, centre_q, std::sqrt(r2));
}

}  // namespace forestinv::trees
