#include "forestinv/odometry/deskew.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "forestinv/core/error.hpp"
#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {

Eigen::Isometry3d BodyPoseAt(const std::vector<PoseSample>& samples, int64_t stamp_ns) {
  if (samples.empty()) throw Error("odometry: no propagated poses to deskew with");
  auto it = std::upper_bound(samples.begin(), samples.end(), stamp_ns,
                             [](int64_t t, const PoseSample& s) { return t < s.stamp_ns; });
  const PoseSample& s = it == samples.begin() ? samples.front() : *std::prev(it);
  const double dt = (stamp_ns - s.stamp_ns) * 1e-9;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = s.world_from_body * ExpSO3(s.rates.omega_body_rad_s * dt);
  pose.translation() = s.position_m + s.velocity_m_s * dt + 0.5 * s.rates.accel_world_m_s2 * dt * dt;
  return pose;
}

int64_t ScanEndStamp(const Scan& scan) {
  const PointField* t = scan.cloud.FindField(fields::kTimeOffsetNs);
  if (t == nullptr || t->values.empty()) return scan.stamp_ns;
  const double last = *std::max_element(t->values.begin(), t->values.end());
  return scan.stamp_ns + static_cast<int64_t>(last);
}

std::vector<Eigen::Vector3d> DeskewScan(const Scan& scan, const std::vector<PoseSample>& samples,
                                        const Eigen::Isometry3d& imu_from_lidar, int64_t end_stamp_ns) {
  const size_t n = scan.cloud.size();
  std::vector<Eigen::Vector3d> out(n);
  const Eigen::Isometry3d body_end_from_world = BodyPoseAt(samples, end_stamp_ns).inverse();
  const PointField* t = scan.cloud.FindField(fields::kTimeOffsetNs);
  if (t == nullptr) {
    const Eigen::Isometry3d end_from_lidar = body_end_from_world * BodyPoseAt(samples, scan.stamp_ns) * imu_from_lidar;
    for (size_t i = 0; i < n; ++i) out[i] = end_from_lidar * scan.cloud.xyz[i];
    return out;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const int64_t stamp = scan.stamp_ns + static_cast<int64_t>(t->values[i]);
      out[i] = body_end_from_world * (BodyPoseAt(samples, stamp) * (imu_from_lidar * scan.cloud.xyz[i]));
    }
  });
  return out;
}

}  // namespace forestinv::odometry
