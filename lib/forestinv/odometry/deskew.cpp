#include "forestinv/odometry/deskew.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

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

namespace {

// One pose sample's motion, premultiplied by the end pose's inverse E: a
// point q (IMU frame) taken dt after the sample lands at
//   E (R_s Exp(ω dt) q + p_s + v dt + ½ a dt²)
//   = m Exp(ω dt) q + c + v dt + a dt²   (m = E_R R_s, c = E p_s, v = E_R v, a = ½ E_R a),
// what BodyPoseAt and two transforms gave, in a third of the arithmetic.
struct SegmentMotion {
  int64_t stamp_ns = 0;
  Eigen::Matrix3d m;
  Eigen::Vector3d c, v, a, omega;
};

// Exp(w) q by Rodrigues' formula, with ExpSO3's coefficients.
Eigen::Vector3d RotateByExp(const Eigen::Vector3d& w, const Eigen::Vector3d& q) {
  const double a2 = w.squaredNorm();
  double s, c;  // sin θ / θ and (1 − cos θ) / θ²
  if (a2 < 1e-4) {
    s = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0);
    c = 0.5 - a2 / 24.0 * (1.0 - a2 / 30.0);
  } else {
    const double angle = std::sqrt(a2);
    s = std::sin(angle) / angle;
    c = (1.0 - std::cos(angle)) / a2;
  }
  const Eigen::Vector3d wq = w.cross(q);
  return q + s * wq + c * w.cross(wq);
}

}  // namespace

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
  const Eigen::Matrix3d& e = body_end_from_world.linear();
  std::vector<SegmentMotion> motion(samples.size());
  for (size_t j = 0; j < samples.size(); ++j) {
    const PoseSample& s = samples[j];
    SegmentMotion& g = motion[j];
    g.stamp_ns = s.stamp_ns;
    g.m = e * s.world_from_body;
    g.c = body_end_from_world * s.position_m;
    g.v = e * s.velocity_m_s;
    g.a = 0.5 * (e * s.rates.accel_world_m_s2);
    g.omega = s.rates.omega_body_rad_s;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    size_t j = 0;  // the segment of the block's last point: a scan's points come in time order
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const int64_t stamp = scan.stamp_ns + static_cast<int64_t>(t->values[i]);
      // The last sample at or before the stamp (the first before them all), as BodyPoseAt.
      if (!(motion[j].stamp_ns <= stamp && (j + 1 == motion.size() || stamp < motion[j + 1].stamp_ns))) {
        const auto it = std::upper_bound(motion.begin(), motion.end(), stamp,
                                         [](int64_t s, const SegmentMotion& g) { return s < g.stamp_ns; });
        j = it == motion.begin() ? 0 : static_cast<size_t>(std::prev(it) - motion.begin());
      }
      const SegmentMotion& g = motion[j];
      const double dt = (stamp - g.stamp_ns) * 1e-9;
      const Eigen::Vector3d q = imu_from_lidar * scan.cloud.xyz[i];
      out[i] = g.m * RotateByExp(g.omega * dt, q) + g.c + g.v * dt + g.a * (dt * dt);
    }
  });
  return out;
}

}  // namespace forestinv::odometry
