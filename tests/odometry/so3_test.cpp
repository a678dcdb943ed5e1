// SO(3) helpers: exp and log are inverses (small angles included), the skew
// matrix is the cross product, exp of a rotation vector matches AngleAxis.
#include "forestinv/odometry/so3.hpp"

#include <gtest/gtest.h>

namespace forestinv::odometry {
namespace {

TEST(So3, ExpAndLogAreInverses) {
  for (const Eigen::Vector3d& theta :
       {Eigen::Vector3d(0.3, -1.2, 0.7), Eigen::Vector3d(1e-12, 0, -2e-12), Eigen::Vector3d(0, 0, 3.0)}) {
    EXPECT_LT((LogSO3(ExpSO3(theta)) - theta).norm(), 1e-9) << theta.transpose();
    EXPECT_LT((ExpSO3(theta) * ExpSO3(theta).transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  // Both sides of the series / closed-form switch at 0.01 rad.
  for (double angle : {0.5, 0.0100001, 0.0099999, 0.003, 1e-7}) {
    EXPECT_LT((ExpSO3(angle * axis) - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 1e-15) << angle;
  }
}

TEST(So3, SkewIsTheCrossProduct) {
  const Eigen::Vector3d a(1, -2, 0.5), b(0.3, 0.4, -5);
  EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-12);
  EXPECT_LT((Skew(a) + Skew(a).transpose()).norm(), 1e-15);
}

}  // namespace
}  // namespace forestinv::odometry
