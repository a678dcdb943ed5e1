#pragma once
// Rotation helpers for the error-state filter: the skew matrix and the SO(3)
// exponential and logarithm (Solà, "A micro Lie theory for state estimation in
// robotics", 2018, eqs. 69 and 71), with their small-angle forms.
#include <Eigen/Geometry>
#include <cmath>

namespace forestinv::odometry {

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// exp([θ]×): the rotation by |θ| about θ/|θ|.
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  if (angle < 1e-10) return Eigen::Matrix3d::Identity() + Skew(theta);
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

// The rotation vector θ with ExpSO3(θ) = r, |θ| ≤ π.
inline Eigen::Vector3d LogSO3(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

}  // namespace forestinv::odometry
