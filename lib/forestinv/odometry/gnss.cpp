#include "forestinv/odometry/gnss.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <Eigen/SVD>

namespace forestinv::odometry {

namespace {

Eigen::Vector3d Antenna(const config::OdometryOptions& o) {
  return {o.gnss_antenna_in_body_m[0], o.gnss_antenna_in_body_m[1], o.gnss_antenna_in_body_m[2]};
}

// Least-squares enu_from_map for matched points (map → enu), unweighted.
Eigen::Isometry3d ClosedFormAlignment(const std::vector<Eigen::Vector3d>& map, const std::vector<Eigen::Vector3d>& enu,
                                      bool levelled) {
  Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mq = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < map.size(); ++i) {
    mp += map[i];
    mq += enu[i];
  }
  mp /= static_cast<double>(map.size());
  mq /= static_cast<double>(map.size());
  Eigen::Matrix3d rotation;
  if (levelled) {
    double sxx = 0, sxy = 0;
    for (size_t i = 0; i < map.size(); ++i) {
      const Eigen::Vector3d p = map[i] - mp, q = enu[i] - mq;
      sxx += p.x() * q.x() + p.y() * q.y();
      sxy += p.x() * q.y() - p.y() * q.x();
    }
    rotation = Eigen::AngleAxisd(std::atan2(sxy, sxx), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < map.size(); ++i) h += (map[i] - mp) * (enu[i] - mq).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    rotation = svd.matrixV() * d * svd.matrixU().transpose();
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rotation;
  out.translation() = mq - rotation * mp;
  return out;
}

}  // namespace

GnssObservations MakeGnssObservations(const std::vector<GnssFix>& fixes,
                                      const std::vector<io::StampedPose>& trajectory,
                                      const std::vector<int64_t>& keyframe_stamps,
                                      const std::vector<Eigen::Isometry3d>& keyframe_poses,
                                      const config::OdometryOptions& o) {
  GnssObservations out;
  out.fixes = fixes.size();
  if (trajectory.empty() || keyframe_stamps.empty()) {
    out.dropped_outside = fixes.size();
    return out;
  }
  const Eigen::Vector3d antenna = Antenna(o);
  std::optional<LocalTangentFrame> frame;
  for (const GnssFix& fix : fixes) {
    if (fix.status < 0 || !std::isfinite(fix.latitude_deg) || !std::isfinite(fix.longitude_deg) ||
        !std::isfinite(fix.altitude_m) || std::abs(fix.latitude_deg) > 90 || std::abs(fix.longitude_deg) > 360) {
      ++out.dropped_no_fix;
      continue;
    }
    Eigen::Vector3d sigma;
    for (int i = 0; i < 3; ++i) {
      const double v = fix.position_variance_m2[i];
      sigma[i] = std::isfinite(v) && v > 0 ? std::sqrt(v) : o.gnss_default_sigma_m;
    }
    if (sigma.maxCoeff() > o.gnss_max_sigma_m) {
      ++out.dropped_sigma;
      continue;
    }
    if (fix.stamp_ns < trajectory.front().stamp_ns || fix.stamp_ns > trajectory.back().stamp_ns) {
      ++out.dropped_outside;
      continue;
    }
    const Geodetic g{fix.latitude_deg, fix.longitude_deg, fix.altitude_m};
    if (!frame) {
      frame.emplace(g);
      out.origin = g;
      out.has_origin = true;
    }
    GnssObservation obs;
    obs.stamp_ns = fix.stamp_ns;
    const auto next = std::lower_bound(keyframe_stamps.begin(), keyframe_stamps.end(), fix.stamp_ns);
    size_t k = static_cast<size_t>(next - keyframe_stamps.begin());
    if (k == keyframe_stamps.size() || (k > 0 && fix.stamp_ns - keyframe_stamps[k - 1] < keyframe_stamps[k] - fix.stamp_ns)) {
      --k;
    }
    obs.keyframe = k;
    obs.antenna_in_keyframe = keyframe_poses[k].inverse() * (io::PoseAt(trajectory, fix.stamp_ns) * antenna);
    obs.enu_m = frame->EnuFromGeodetic(g);
    obs.sigma_m = sigma.cwiseMax(o.gnss_min_sigma_m);
    out.observations.push_back(obs);
  }
  return out;
}

GnssAlignment AlignToGnss(const std::vector<GnssObservation>& observations,
                          const std::vector<Eigen::Isometry3d>& poses, bool levelled,
                          const config::OdometryOptions& o) {
  GnssAlignment out;
  std::vector<Eigen::Vector3d> map, enu;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300), high = -low;
  for (const GnssObservation& obs : observations) {
    if (obs.keyframe >= poses.size()) continue;
    map.push_back(poses[obs.keyframe] * obs.antenna_in_keyframe);
    enu.push_back(obs.enu_m);
    low = low.cwiseMin(map.back().head<2>());
    high = high.cwiseMax(map.back().head<2>());
  }
  out.used = map.size();
  if (map.size() < 3) {
    out.why_not = fmt::format("{} usable GNSS fixes (3 or more needed)", map.size());
    return out;
  }
  out.extent_m = (high - low).norm();
  if (out.extent_m < o.gnss_min_extent_m) {
    out.why_not = fmt::format("the GNSS fixes span {:.1f} m of path, under odometry.gnss_min_extent_m = {:.1f} m: "
                              "the map's heading cannot be found from them",
                              out.extent_m, o.gnss_min_extent_m);
    return out;
  }
  const Eigen::Isometry3d start = ClosedFormAlignment(map, enu, levelled);

  // Robust refinement; the keyframe poses are held.
  std::vector<Eigen::Vector3d> t(poses.size());
  std::vector<Eigen::Quaterniond> q(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    t[k] = poses[k].translation();
    q[k] = Eigen::Quaterniond(poses[k].linear()).normalized();
  }
  Eigen::Vector3d t_em = start.translation();
  double yaw = std::atan2(start.linear()(1, 0), start.linear()(0, 0));
  Eigen::Quaterniond q_em(start.linear());
  ceres::Problem problem;
  const double loss_scale = o.gnss_loss_sigmas * o.gnss_loss_sigmas;
  std::vector<bool> used_keyframe(poses.size(), false);
  for (const GnssObservation& obs : observations) {
    if (obs.keyframe >= poses.size()) continue;
    const size_t k = obs.keyframe;
    if (levelled) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GnssYawError, 3, 1, 3, 3, 4>(new GnssYawError(obs)),
                               new ceres::CauchyLoss(loss_scale), &yaw, t_em.data(), t[k].data(), q[k].coeffs().data());
    } else {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<GnssRotationError, 3, 4, 3, 3, 4>(new GnssRotationError(obs)),
          new ceres::CauchyLoss(loss_scale), q_em.coeffs().data(), t_em.data(), t[k].data(), q[k].coeffs().data());
    }
    used_keyframe[k] = true;
  }
  for (size_t k = 0; k < poses.size(); ++k) {
    if (!used_keyframe[k]) continue;
    problem.SetParameterBlockConstant(t[k].data());
    problem.SetParameterBlockConstant(q[k].coeffs().data());
  }
  if (!levelled) problem.SetManifold(q_em.coeffs().data(), new ceres::EigenQuaternionManifold());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  out.enu_from_map = Eigen::Isometry3d::Identity();
  out.enu_from_map.linear() = levelled ? Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix()
                                       : q_em.normalized().toRotationMatrix();
  out.enu_from_map.translation() = t_em;
  double horizontal = 0, vertical = 0;
  size_t inliers = 0;
  size_t i = 0;
  for (const GnssObservation& obs : observations) {
    if (obs.keyframe >= poses.size()) continue;
    const Eigen::Vector3d r = out.enu_from_map * map[i++] - obs.enu_m;
    if (r.cwiseQuotient(obs.sigma_m).cwiseAbs().maxCoeff() > o.gnss_loss_sigmas) {
      ++out.outliers;
      continue;
    }
    horizontal += r.head<2>().squaredNorm();
    vertical += r.z() * r.z();
    ++inliers;
  }
  if (inliers > 0) {
    out.rms_horizontal_m = std::sqrt(horizontal / static_cast<double>(inliers));
    out.rms_vertical_m = std::sqrt(vertical / static_cast<double>(inliers));
  }
  out.valid = true;
  return out;
}

}  // namespace forestinv::odometry
