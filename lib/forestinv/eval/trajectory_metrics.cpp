#include "forestinv/eval/trajectory_metrics.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::vector<TimedPose> SortedByStamp(std::vector<TimedPose> poses) {
  std::stable_sort(poses.begin(), poses.end(),
                   [](const TimedPose& a, const TimedPose& b) { return a.stamp_ns < b.stamp_ns; });
  return poses;
}

Eigen::Isometry3d Interpolate(const TimedPose& a, const TimedPose& b, int64_t stamp_ns) {
  const double f = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  const Eigen::Quaterniond qa(a.world_from_body.rotation()), qb(b.world_from_body.rotation());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = qa.slerp(f, qb).toRotationMatrix();
  out.translation() = (1 - f) * a.world_from_body.translation() + f * b.world_from_body.translation();
  return out;
}

double AngleDeg(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle() * kRadToDeg; }

}  // namespace

bool TrajectoryEvalOptions::Check(std::string* why) const {
  if (max_time_gap_ns <= 0) {
    *why = "max_time_gap_ns must be positive";
    return false;
  }
  if (!(rpe_segment_m > 0) || !std::isfinite(rpe_segment_m)) {
    *why = "rpe_segment_m must be positive and finite";
    return false;
  }
  if (align_scale && !align) {
    *why = "align_scale needs align";
    return false;
  }
  return true;
}

ErrorStats ComputeErrorStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0, sum_sq = 0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  const double n = static_cast<double>(errors.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.stddev = std::sqrt(var / n);
  const auto [lo, hi] = std::minmax_element(errors.begin(), errors.end());
  s.min = *lo;
  s.max = *hi;
  const size_t mid = errors.size() / 2;
  std::nth_element(errors.begin(), errors.begin() + mid, errors.end());
  s.median = errors[mid];
  if (errors.size() % 2 == 0)
    s.median = 0.5 * (s.median + *std::max_element(errors.begin(), errors.begin() + mid));
  return s;
}

std::vector<AssociatedPose> AssociateByTime(const std::vector<TimedPose>& estimate,
                                            const std::vector<TimedPose>& truth, int64_t max_time_gap_ns) {
  const std::vector<TimedPose> est = SortedByStamp(estimate);
  const std::vector<TimedPose> ref = SortedByStamp(truth);
  std::vector<AssociatedPose> out;
  out.reserve(est.size());
  for (const TimedPose& e : est) {
    const auto next = std::lower_bound(ref.begin(), ref.end(), e.stamp_ns,
                                       [](const TimedPose& p, int64_t t) { return p.stamp_ns < t; });
    if (next == ref.end()) break;  // past the end of the truth (estimates are sorted)
    AssociatedPose a;
    a.stamp_ns = e.stamp_ns;
    a.estimate = e.world_from_body;
    if (next->stamp_ns == e.stamp_ns) {
      a.truth = next->world_from_body;
    } else {
      if (next == ref.begin()) continue;  // before the truth starts
      const auto prev = next - 1;
      if (next->stamp_ns - prev->stamp_ns > max_time_gap_ns) continue;
      a.truth = Interpolate(*prev, *next, e.stamp_ns);
    }
    out.push_back(a);
  }
  return out;
}

Similarity AlignUmeyama(const std::vector<Eigen::Vector3d>& estimate_points,
                        const std::vector<Eigen::Vector3d>& truth_points, bool with_scale) {
  if (estimate_points.size() != truth_points.size()) throw Error("alignment: point lists differ in length");
  const size_t n = estimate_points.size();
  if (n < 3) throw Error("alignment: needs at least 3 associated poses, got " + std::to_string(n));
  Eigen::Vector3d mean_x = Eigen::Vector3d::Zero(), mean_y = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mean_x += estimate_points[i];
    mean_y += truth_points[i];
  }
  mean_x /= static_cast<double>(n);
  mean_y /= static_cast<double>(n);
  // Umeyama eq. (38)-(42): Σxy = (1/n) Σ (y − μy)(x − μx)ᵀ = U D Vᵀ, R = U S Vᵀ
  // with S flipping the last axis when det(U)·det(V) < 0 (a reflection would
  // fit better than any rotation), c = tr(D S) / σx², t = μy − c R μx.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_x = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dx = estimate_points[i] - mean_x;
    sigma += (truth_points[i] - mean_y) * dx.transpose();
    var_x += dx.squaredNorm();
  }
  sigma /= static_cast<double>(n);
  var_x /= static_cast<double>(n);
  if (!(var_x > 1e-18)) throw Error("alignment: the estimate does not move, so no alignment is defined");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2) = -1;
  Similarity out;
  const Eigen::Matrix3d r = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  out.scale = with_scale ? svd.singularValues().dot(s) / var_x : 1.0;
  out.truth_from_estimate.linear() = r;
  out.truth_from_estimate.translation() = mean_y - out.scale * r * mean_x;
  return out;
}

TrajectoryMetrics EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                     const std::vector<TimedPose>& truth,
                                     const TrajectoryEvalOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("evaluate trajectory: " + why);
  TrajectoryMetrics m;
  m.num_estimate_poses = estimate.size();
  m.num_truth_poses = truth.size();
  const std::vector<AssociatedPose> pairs = AssociateByTime(estimate, truth, options.max_time_gap_ns);
  m.num_associated = pairs.size();
  if (pairs.size() < 3) {
    throw Error("evaluate trajectory: only " + std::to_string(pairs.size()) + " of " +
                std::to_string(estimate.size()) + " estimate poses have truth on both sides within " +
                fmt::format("{:.3f}", options.max_time_gap_ns * 1e-9) +
                " s (is the truth sparser than the time-gap limit, or in another clock?)");
  }
  if (options.align) {
    std::vector<Eigen::Vector3d> x, y;
    for (const auto& p : pairs) {
      x.push_back(p.estimate.translation());
      y.push_back(p.truth.translation());
    }
    m.alignment = AlignUmeyama(x, y, options.align_scale);
  }
  const Eigen::Matrix3d r_align = m.alignment.truth_from_estimate.linear();
  std::vector<double> ate_t, ate_r;
  for (const auto& p : pairs) {
    ate_t.push_back((p.truth.translation() - m.alignment.Apply(p.estimate.translation())).norm());
    ate_r.push_back(AngleDeg(p.truth.linear().transpose() * r_align * p.estimate.linear()));
  }
  m.ate_translation_m = ComputeErrorStats(ate_t);
  m.ate_rotation_deg = ComputeErrorStats(ate_r);

  // RPE (KITTI-style): from every start pose, the first pose at least
  // rpe_segment_m further along the truth path; the relative motions compared
  // in the start pose's body frame, so a rigid alignment does not change them
  // (only the scale of a Sim(3) alignment is applied).
  std::vector<double> along(pairs.size(), 0.0);
  for (size_t k = 1; k < pairs.size(); ++k) {
    along[k] = along[k - 1] + (pairs[k].truth.translation() - pairs[k - 1].truth.translation()).norm();
  }
  m.path_length_m = along.back();
  std::vector<double> rpe_t;
  double pct_sum = 0, rot_sum = 0;
  size_t j = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < pairs.size() && along[j] - along[i] < options.rpe_segment_m) ++j;
    if (j >= pairs.size()) break;
    const double dist = along[j] - along[i];
    const Eigen::Isometry3d truth_delta = pairs[i].truth.inverse() * pairs[j].truth;
    Eigen::Isometry3d est_delta = pairs[i].estimate.inverse() * pairs[j].estimate;
    est_delta.translation() *= m.alignment.scale;
    const Eigen::Isometry3d err = truth_delta.inverse() * est_delta;
    rpe_t.push_back(err.translation().norm());
    pct_sum += 100.0 * err.translation().norm() / dist;
    rot_sum += 100.0 * AngleDeg(err.linear()) / dist;
  }
  m.rpe_segments = rpe_t.size();
  m.rpe_translation_m = ComputeErrorStats(rpe_t);
  if (!rpe_t.empty()) {
    m.rpe_translation_pct = pct_sum / static_cast<double>(rpe_t.size());
    m.rpe_rotation_deg_per_100m = rot_sum / static_cast<double>(rpe_t.size());
  }
  return m;
}

}  // namespace forestinv::eval
