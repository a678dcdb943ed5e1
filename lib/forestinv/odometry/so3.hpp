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
// Rodrigues: I + (sin θ/θ)[θ]× + ((1 − cos θ)/θ²)[θ]×². Below 0.01 rad (every
// per-point deskew step) the two factors come from their Taylor series, which
// are exact to double precision there and need no sin/cos.
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& theta) {
  const double a2 = theta.squaredNorm();
  const Eigen::Matrix3d k = Skew(theta);
  if (a2 < 1e-4) {
    const double s = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0);   // sin θ / θ
    const double c = 0.5 - a2 / 24.0 * (1.0 - a2 / 30.0);  // (1 − cos θ) / θ²
    return Eigen::Matrix3d::Identity() + s * k + c * k * k;
  }
  const double angle = std::sqrt(a2);
  return Eigen::AngleAxisd(angle, theta / angle).toRotationMatrix();
}

// The rotation vector θ with ExpSO3(θ) = r, |θ| ≤ π.
inline Eigen::Vector3d LogSO3(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

}  // namespace forestinv::odometry
