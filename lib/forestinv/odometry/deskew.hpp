#pragma once
// Motion compensation of a scan: a spinning or scanning LiDAR takes a sweep's
// points over ~100 ms while the platform moves, so each point is placed with
// the body pose at its own time (from the IMU propagation) and expressed in
// the body frame at the end of the sweep, the time the filter estimates:
//   p_end = (world_from_body(t_end))⁻¹ · world_from_body(t_i) · imu_from_lidar · p_lidar.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "forestinv/core/log_messages.hpp"
#include "forestinv/odometry/imu_propagation.hpp"

namespace forestinv::odometry {

// The propagated state at an IMU sample time and the rates used from then on.
struct PoseSample {
  int64_t stamp_ns = 0;
  Eigen::Matrix3d world_from_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  ImuRates rates;
};

// The body pose at stamp_ns: from the last sample at or before it (or the first
// one, extrapolating backwards), with that sample's rates held constant.
// `samples` must be non-empty and sorted by stamp.
Eigen::Isometry3d BodyPoseAt(const std::vector<PoseSample>& samples, int64_t stamp_ns);

// The scan's points in the body frame at end_stamp_ns. Per-point times come from
// the scan's time_offset_ns field (relative to scan.stamp_ns); without it every
// point is taken at scan.stamp_ns. Parallel over points, same result on any
// thread count.
std::vector<Eigen::Vector3d> DeskewScan(const Scan& scan, const std::vector<PoseSample>& samples,
                                        const Eigen::Isometry3d& imu_from_lidar, int64_t end_stamp_ns);

// The time of the scan's last point (its stamp when it has no per-point time).
int64_t ScanEndStamp(const Scan& scan);

}  // namespace forestinv::odometry
