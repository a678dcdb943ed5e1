#include "forestinv/odometry/pose_graph.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

#include "forestinv/core/error.hpp"

namespace forestinv::odometry {

namespace {

// r = [ R_aᵀ(t_b − t_a) − t_ab ; 2 vec(q_ab⁻¹ q_aᵀ q_b) ], whitened: the
// translation error in a's frame and the small rotation angle between the
// measured and the estimated relative rotation (2·vec(q) ≈ the rotation
// vector for small errors).
struct RelativePoseError {
  RelativePoseError(const Eigen::Isometry3d& a_T_b, double sigma_m, double sigma_rad)
      : t_ab(a_T_b.translation()), q_ab_inverse(Eigen::Quaterniond(a_T_b.linear()).conjugate()),
        inv_sigma_m(1.0 / sigma_m), inv_sigma_rad(1.0 / sigma_rad) {}

  template <class T>
  bool operator()(const T* ta, const T* qa, const T* tb, const T* qb, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(ta), pb(tb);
    const Eigen::Map<const Eigen::Quaternion<T>> ra(qa), rb(qb);
    const Eigen::Quaternion<T> ra_inverse = ra.conjugate();
    const Eigen::Matrix<T, 3, 1> t_est = ra_inverse * (pb - pa);
    const Eigen::Quaternion<T> dq = q_ab_inverse.cast<T>() * (ra_inverse * rb);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r.template head<3>() = (t_est - t_ab.cast<T>()) * T(inv_sigma_m);
    r.template tail<3>() = T(2.0) * dq.vec() * T(inv_sigma_rad);
    return true;
  }

  Eigen::Vector3d t_ab;
  Eigen::Quaterniond q_ab_inverse;
  double inv_sigma_m, inv_sigma_rad;
};

// The world's up seen in the body frame, Rᵀ e_z, against the filter's: two
// degrees of freedom (roll, pitch); yaw is left free.
struct GravityError {
  GravityError(const Eigen::Matrix3d& world_from_body, double sigma_rad)
      : up_body(world_from_body.transpose() * Eigen::Vector3d::UnitZ()), inv_sigma(1.0 / sigma_rad) {}

  template <class T>
  bool operator()(const T* q, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> r(q);
    const Eigen::Matrix<T, 3, 1> up = r.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(residual);
    out = (up - up_body.cast<T>()) * T(inv_sigma);
    return true;
  }

  Eigen::Vector3d up_body;
  double inv_sigma;
};

}  // namespace

PoseGraphResult OptimisePoseGraph(const std::vector<Eigen::Isometry3d>& initial,
                                  const std::vector<PoseGraphEdge>& edges, double gravity_sigma_rad,
                                  const PoseGraphGnss* gnss) {
  PoseGraphResult result;
  result.poses = initial;
  if (gnss != nullptr) result.enu_from_map = gnss->enu_from_map;
  if (initial.size() < 2 || edges.empty()) return result;
  const size_t n = initial.size();
  std::vector<Eigen::Vector3d> t(n);
  std::vector<Eigen::Quaterniond> q(n);
  for (size_t i = 0; i < n; ++i) {
    t[i] = initial[i].translation();
    q[i] = Eigen::Quaterniond(initial[i].linear()).normalized();
  }
  ceres::Problem problem;
  for (size_t i = 0; i < n; ++i) {
    problem.AddParameterBlock(t[i].data(), 3);
    problem.AddParameterBlock(q[i].coeffs().data(), 4, new ceres::EigenQuaternionManifold());
  }
  for (const PoseGraphEdge& e : edges) {
    if (e.from >= n || e.to >= n || e.from == e.to) throw Error("odometry: pose graph edge out of range");
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseError, 6, 3, 4, 3, 4>(
        new RelativePoseError(e.from_T_to, e.sigma_m, e.sigma_rad));
    ceres::LossFunction* loss = e.cauchy_scale > 0 ? new ceres::CauchyLoss(e.cauchy_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, t[e.from].data(), q[e.from].coeffs().data(), t[e.to].data(),
                             q[e.to].coeffs().data());
  }
  if (gravity_sigma_rad > 0) {
    for (size_t i = 1; i < n; ++i) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GravityError, 3, 4>(
                                   new GravityError(initial[i].linear(), gravity_sigma_rad)),
                               nullptr, q[i].coeffs().data());
    }
  }
  Eigen::Vector3d t_em = result.enu_from_map.translation();
  double yaw = std::atan2(result.enu_from_map.linear()(1, 0), result.enu_from_map.linear()(0, 0));
  Eigen::Quaterniond q_em(result.enu_from_map.linear());
  if (gnss != nullptr && !gnss->observations.empty()) {
    if (!gnss->levelled) problem.AddParameterBlock(q_em.coeffs().data(), 4, new ceres::EigenQuaternionManifold());
    for (const GnssObservation& obs : gnss->observations) {
      if (obs.keyframe >= n) throw Error("odometry: GNSS observation on a keyframe out of range");
      const size_t k = obs.keyframe;
      auto* loss = new ceres::CauchyLoss(gnss->cauchy_scale);
      if (gnss->levelled) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GnssYawError, 3, 1, 3, 3, 4>(new GnssYawError(obs)),
                                 loss, &yaw, t_em.data(), t[k].data(), q[k].coeffs().data());
      } else {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<GnssRotationError, 3, 4, 3, 3, 4>(new GnssRotationError(obs)), loss,
            q_em.coeffs().data(), t_em.data(), t[k].data(), q[k].coeffs().data());
      }
    }
  }
  problem.SetParameterBlockConstant(t[0].data());
  problem.SetParameterBlockConstant(q[0].coeffs().data());

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  if (!ceres::IsSparseLinearAlgebraLibraryTypeAvailable(options.sparse_linear_algebra_library_type)) {
    options.linear_solver_type = ceres::DENSE_QR;  // a few hundred keyframes: still quick
  }
  options.max_num_iterations = 100;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  if (gnss != nullptr && !gnss->observations.empty()) {
    result.enu_from_map = Eigen::Isometry3d::Identity();
    result.enu_from_map.linear() = gnss->levelled ? Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix()
                                                  : q_em.normalized().toRotationMatrix();
    result.enu_from_map.translation() = t_em;
  }
  for (size_t i = 0; i < n; ++i) {
    result.poses[i] = Eigen::Isometry3d::Identity();
    result.poses[i].linear() = q[i].normalized().toRotationMatrix();
    result.poses[i].translation() = t[i];
  }
  return result;
}

}  // namespace forestinv::odometry
