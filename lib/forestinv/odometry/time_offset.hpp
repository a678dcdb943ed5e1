#pragma once
// A check of the IMU–LiDAR time offset left in the data. The scan poses are
// pinned by registration to where the scans fit the map, i.e. to the LiDAR's
// clock; the gyro integrates on the IMU's clock. If the LiDAR stamps lag by δ,
// the pose stamped t is the body's pose at IMU time t + δ, so the rotation
// between consecutive scan poses matches the gyro integrated over the window
// shifted by δ. The offset is the shift τ minimising
//   Σ_k ‖Log(R_kᵀ R_{k+1}) − ∫_{t_k+τ}^{t_{k+1}+τ} (ω − b_g) dt‖²
// over a grid, refined by a parabola through the best three. The angular
// accelerations of bumps and turns give it its signal; with the filter
// trusting the IMU a little, the estimate is slightly shrunk towards zero, so
// it serves to detect an offset, not to calibrate one exactly.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/tum.hpp"

namespace forestinv::odometry {

struct TimeOffsetEstimate {
  bool valid = false;    // enough windows with IMU coverage and rotation to judge
  double offset_s = 0;   // δ: add it to input.lidar_time_offset_s
  size_t windows = 0;    // scan pairs used
  double rms_at_zero_rad = 0, rms_at_offset_rad = 0;  // misfit per window
};

// What the check needs of an IMU sample: a third of an ImuSample, for a log
// kept over a whole survey.
struct GyroSample {
  int64_t stamp_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
};

// Gyro samples sorted by stamp; windows that touch an IMU gap (a sample
// spacing over 3× the median) are skipped.
TimeOffsetEstimate EstimateTimeOffset(const std::vector<io::StampedPose>& trajectory,
                                      const std::vector<GyroSample>& gyro, const Eigen::Vector3d& gyro_bias_rad_s,
                                      double max_offset_s = 0.1);

}  // namespace forestinv::odometry
