#pragma once
// Test helpers: the true pose at any time (interpolated between the
// simulator's IMU-rate truth poses) and the absolute trajectory error after a
// rigid SE(3) alignment (Umeyama, "Least-squares estimation of transformation
// parameters between two point patterns", PAMI 1991, without scale).
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

#include "forestinv/io/tum.hpp"

namespace forestinv::odometry::testing {

// Linear in position, slerp in rotation; clamps outside the truth's span.
inline Eigen::Isometry3d TruthAt(const std::vector<io::StampedPose>& truth, int64_t stamp_ns) {
  return io::PoseAt(truth, stamp_ns);
}

// The rigid transform T minimising Σ |T·from_i − to_i|².
inline Eigen::Isometry3d Umeyama(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    mf += from[i];
    mt += to[i];
  }
  mf /= double(from.size());
  mt /= double(to.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) cov += (to[i] - mt) * (from[i] - mf).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) s(2, 2) = -1;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixU() * s * svd.matrixV().transpose();
  t.translation() = mt - t.linear() * mf;
  return t;
}

struct Ate {
  double rmse_m = 0, mean_m = 0, max_m = 0;  // after the Umeyama alignment
  // Orientation error relative to the first pose, R_true(0)ᵀR_true(i) against
  // R_est(0)ᵀR_est(i): independent of the alignment, which a nearly straight
  // path leaves poorly determined about its own direction.
  double rotation_rmse_deg = 0;
  // Position error with the first poses put on top of each other (no fit): the drift.
  double first_pose_aligned_max_m = 0;
  size_t n = 0;
};

inline Ate ComputeAte(const std::vector<io::StampedPose>& estimate, const std::vector<io::StampedPose>& truth) {
  std::vector<Eigen::Vector3d> from, to;
  std::vector<Eigen::Matrix3d> truth_rot;
  for (const auto& p : estimate) {
    const Eigen::Isometry3d t = TruthAt(truth, p.stamp_ns);
    from.push_back(p.world_from_body.translation());
    to.push_back(t.translation());
    truth_rot.push_back(t.linear());
  }
  const Eigen::Isometry3d align = Umeyama(from, to);
  Ate ate;
  ate.n = from.size();
  double rot_ss = 0;
  const Eigen::Isometry3d first_truth = TruthAt(truth, estimate.front().stamp_ns);
  const Eigen::Isometry3d first_align = first_truth * estimate.front().world_from_body.inverse();
  for (size_t i = 0; i < from.size(); ++i) {
    const double e = (align * from[i] - to[i]).norm();
    ate.rmse_m += e * e;
    ate.mean_m += e;
    ate.max_m = std::max(ate.max_m, e);
    const Eigen::Matrix3d true_rel = first_truth.linear().transpose() * truth_rot[i];
    const Eigen::Matrix3d est_rel =
        estimate.front().world_from_body.linear().transpose() * estimate[i].world_from_body.linear();
    const double deg = Eigen::AngleAxisd(true_rel.transpose() * est_rel).angle() * 180.0 / M_PI;
    rot_ss += deg * deg;
    ate.first_pose_aligned_max_m = std::max(ate.first_pose_aligned_max_m, (first_align * from[i] - to[i]).norm());
  }
  ate.rmse_m = std::sqrt(ate.rmse_m / double(ate.n));
  ate.mean_m /= double(ate.n);
  ate.rotation_rmse_deg = std::sqrt(rot_ss / double(ate.n));
  return ate;
}

}  // namespace forestinv::odometry::testing
