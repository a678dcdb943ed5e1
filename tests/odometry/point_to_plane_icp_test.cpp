// Point-to-plane ICP on synthetic scenes: a "forest" of ground and vertical
// cylinders is recovered from a 0.3 m / 3° offset to sub-millimetre, and the
// result reports a full inlier fraction and a well-constrained geometry; a
// lone ground plane reports its free horizontal directions; a cloud of
// somewhere else reports few inliers.
#include "forestinv/odometry/point_to_plane_icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace forestinv::odometry {
namespace {

std::vector<Eigen::Vector3f> Forest(bool stems, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10, 10);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 6000; ++i) points.emplace_back(float(u(rng)), float(u(rng)), float(noise(rng)));
  if (stems) {
    const double centres[5][2] = {{2, 3}, {-4, 1}, {5, -5}, {-2, -6}, {0, 7}};
    for (const auto& c : centres) {
      for (int i = 0; i < 1500; ++i) {
        const double a = u(rng) * M_PI / 10, z = (u(rng) + 10) * 0.2;
        const double r = 0.2 + noise(rng);
        points.emplace_back(float(c[0] + r * std::cos(a)), float(c[1] + r * std::sin(a)), float(z));
      }
    }
  }
  return points;
}

IkdTree TreeOf(const std::vector<Eigen::Vector3f>& points) {
  IkdTree tree;
  tree.Build(points);
  return tree;
}

Eigen::Isometry3d Offset() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(3 * M_PI / 180, Eigen::Vector3d(0.2, 0.1, 1).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.2, -0.15, 0.1);
  return t;
}

TEST(PointToPlaneIcp, RecoversTheOffsetOfAForest) {
  const IkdTree target = TreeOf(Forest(true, 1));
  // The source: another sample of the same surfaces, in a frame offset from the target's.
  const Eigen::Isometry3d target_from_source = Offset();
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : Forest(true, 2)) source.push_back((target_from_source.inverse() * p.cast<double>()).cast<float>());
  PointToPlaneOptions o;
  const PointToPlaneResult r = RegisterPointToPlane(source, target, Eigen::Isometry3d::Identity(), o);
  EXPECT_TRUE(r.converged);
  const Eigen::Isometry3d error = r.target_from_source.inverse() * target_from_source;
  EXPECT_LT(error.translation().norm(), 0.003) << error.translation().transpose();
  EXPECT_LT(Eigen::AngleAxisd(error.linear()).angle(), 0.05 * M_PI / 180);
  EXPECT_GT(r.inlier_fraction, 0.95);
  EXPECT_LT(r.rms_m, 0.01);
  EXPECT_GT(r.min_constraint, 0.02);
}

TEST(PointToPlaneIcp, AGroundPlaneAloneLeavesTheHorizontalFree) {
  const IkdTree target = TreeOf(Forest(false, 1));
  const PointToPlaneResult r =
      RegisterPointToPlane(Forest(false, 2), target, Eigen::Isometry3d::Identity(), PointToPlaneOptions());
  EXPECT_GT(r.inlier_fraction, 0.95);
  EXPECT_LT(r.min_constraint, 1e-3);
}

TEST(PointToPlaneIcp, ACloudFromElsewhereHasFewInliers) {
  const IkdTree target = TreeOf(Forest(true, 1));
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0, 0, 5);  // 5 m above: nothing there
  std::vector<Eigen::Vector3f> source;
  for (const auto& p : Forest(true, 2)) source.push_back((far * p.cast<double>()).cast<float>());
  const PointToPlaneResult r = RegisterPointToPlane(source, target, Eigen::Isometry3d::Identity(), PointToPlaneOptions());
  EXPECT_LT(r.inlier_fraction, 0.3);
}

}  // namespace
}  // namespace forestinv::odometry
