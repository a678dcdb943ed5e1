#pragma once
// A rigid transform written as seven numbers, x y z (m) then the quaternion
// qx qy qz qw (the order of ROS, TUM files and the *_xyz_qxyzw config keys).
#include <Eigen/Geometry>
#include <array>

namespace forestinv {

// The quaternion is normalised, so a config value rounded to a few digits still gives a rotation.
inline Eigen::Isometry3d IsometryFromXyzQxyzw(const std::array<double, 7>& e) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(e[0], e[1], e[2]);
  t.linear() = Eigen::Quaterniond(e[6], e[3], e[4], e[5]).normalized().toRotationMatrix();
  return t;
}

}  // namespace forestinv
