#include "forestinv/odometry/time_offset.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {

namespace {

// The running integral of the bias-corrected gyro (trapezoids), evaluated at
// any time by linear interpolation of the integral.
class GyroIntegral {
 public:
  GyroIntegral(const std::vector<GyroSample>& imu, const Eigen::Vector3d& bias) {
    stamps_.reserve(imu.size());
    integral_.reserve(imu.size());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < imu.size(); ++i) {
      if (i > 0) {
        const double dt = (imu[i].stamp_ns - imu[i - 1].stamp_ns) * 1e-9;
        sum += 0.5 * dt * (imu[i].gyro_rad_s + imu[i - 1].gyro_rad_s - 2 * bias);
      }
      stamps_.push_back(imu[i].stamp_ns);
      integral_.push_back(sum);
    }
    std::vector<int64_t> steps;
    for (size_t i = 1; i < stamps_.size(); ++i) steps.push_back(stamps_[i] - stamps_[i - 1]);
    if (!steps.empty()) {
      std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
      max_step_ns_ = 3 * steps[steps.size() / 2];
    }
  }
  // False outside the samples or across a gap.
  bool Covered(int64_t from_ns, int64_t to_ns) const {
    if (stamps_.size() < 2 || from_ns < stamps_.front() || to_ns > stamps_.back()) return false;
    size_t i = Index(from_ns);
    for (; i + 1 < stamps_.size() && stamps_[i] < to_ns; ++i) {
      if (stamps_[i + 1] - stamps_[i] > max_step_ns_) return false;
    }
    return true;
  }
  Eigen::Vector3d At(double t_ns) const {
    const size_t i = Index(static_cast<int64_t>(std::floor(t_ns)));
    const double f = (t_ns - static_cast<double>(stamps_[i])) / static_cast<double>(stamps_[i + 1] - stamps_[i]);
    return (1 - f) * integral_[i] + f * integral_[i + 1];
  }

 private:
  // The sample at or before t, at most the second last.
  size_t Index(int64_t t) const {
    const auto it = std::upper_bound(stamps_.begin(), stamps_.end(), t);
    const size_t i = it == stamps_.begin() ? 0 : static_cast<size_t>(it - stamps_.begin()) - 1;
    return std::min(i, stamps_.size() - 2);
  }
  std::vector<int64_t> stamps_;
  std::vector<Eigen::Vector3d> integral_;
  int64_t max_step_ns_ = 0;
};

}  // namespace

TimeOffsetEstimate EstimateTimeOffset(const std::vector<io::StampedPose>& trajectory,
                                      const std::vector<GyroSample>& imu, const Eigen::Vector3d& gyro_bias_rad_s,
                                      double max_offset_s) {
  TimeOffsetEstimate estimate;
  if (imu.size() < 10 || trajectory.size() < 10) return estimate;
  const GyroIntegral gyro(imu, gyro_bias_rad_s);
  const int64_t reach_ns = static_cast<int64_t>(max_offset_s * 1e9) + 1;
  struct Window {
    int64_t from_ns, to_ns;
    Eigen::Vector3d rotation;  // Log(R_kᵀ R_{k+1})
  };
  std::vector<Window> windows;
  for (size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const int64_t a = trajectory[k].stamp_ns, b = trajectory[k + 1].stamp_ns;
    if (b <= a || !gyro.Covered(a - reach_ns, b + reach_ns)) continue;
    const Eigen::Matrix3d r = trajectory[k].world_from_body.linear().transpose() * trajectory[k + 1].world_from_body.linear();
    windows.push_back({a, b, LogSO3(r)});
  }
  estimate.windows = windows.size();
  if (windows.size() < 20) return estimate;
  auto cost = [&](double tau_s) {
    double sum = 0;
    const double tau_ns = tau_s * 1e9;
    for (const Window& w : windows) {
      const Eigen::Vector3d imu_rotation = gyro.At(static_cast<double>(w.to_ns) + tau_ns) -
                                           gyro.At(static_cast<double>(w.from_ns) + tau_ns);
      sum += (w.rotation - imu_rotation).squaredNorm();
    }
    return sum;
  };
  constexpr double kStepS = 5e-4;
  const int steps = static_cast<int>(std::lround(max_offset_s / kStepS));
  std::vector<double> costs;
  int best = 0;
  for (int s = -steps; s <= steps; ++s) {
    costs.push_back(cost(s * kStepS));
    if (costs.back() < costs[static_cast<size_t>(best)]) best = static_cast<int>(costs.size()) - 1;
  }
  double offset = (best - steps) * kStepS;
  if (best > 0 && best + 1 < static_cast<int>(costs.size())) {
    const double cm = costs[static_cast<size_t>(best - 1)], c0 = costs[static_cast<size_t>(best)],
                 cp = costs[static_cast<size_t>(best + 1)];
    const double curvature = cm - 2 * c0 + cp;
    if (curvature > 0) offset += 0.5 * kStepS * (cm - cp) / curvature;
  }
  const double n = static_cast<double>(windows.size());
  estimate.offset_s = offset;
  estimate.rms_at_zero_rad = std::sqrt(cost(0) / n);
  estimate.rms_at_offset_rad = std::sqrt(cost(offset) / n);
  // An offset at the edge of the search is no estimate.
  estimate.valid = best > 0 && best + 1 < static_cast<int>(costs.size());
  return estimate;
}

}  // namespace forestinv::odometry
