#include "forestinv/trees/circle_bias.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace forestinv::trees {

CircleBias GeometricFitBias(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                            double radius_m, double sigma2_m2) {
  CircleBias bias;
  if (points_m.size() < 3 || !(radius_m > 0)) return bias;
  std::vector<Eigen::Vector2d> radial;
  radial.reserve(points_m.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const auto& p : points_m) {
    const Eigen::Vector2d d = p - centre_m;
    const double len = d.norm();
    if (!(len > 0)) continue;
    radial.push_back(d / len);
    const Eigen::Vector3d j(radial.back().x(), radial.back().y(), 1.0);  // −J_i; M is the same
    m.noalias() += j * j.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible()) return bias;
  const Eigen::Matrix3d m_inv = lu.inverse();
  const Eigen::Matrix2d c = m_inv.topLeftCorner<2, 2>();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& u : radial) {
    const Eigen::Vector2d t(-u.y(), u.x());
    sum += (1.0 + t.dot(c * t)) * Eigen::Vector3d(u.x(), u.y(), 1.0);
  }
  const Eigen::Vector3d delta = m_inv * sum * (sigma2_m2 / (2.0 * radius_m));
  if (!delta.allFinite()) return bias;
  bias.valid = true;
  bias.centre_m = delta.head<2>();
  bias.radius_m = delta.z();
  return bias;
}

}  // namespace forestinv::trees
