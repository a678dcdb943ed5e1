#pragma once
// A platform's true motion: a smooth (twice differentiable) body trajectory,
// where "body" is the IMU frame. The LiDAR pose is body pose × imu_from_lidar.
#include <Eigen/Geometry>
#include <memory>

namespace forestinv::sim {

struct BodyState {
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();     // kinematic, without gravity
  Eigen::Vector3d angular_velocity_body_rad_s = Eigen::Vector3d::Zero();
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual double DurationS() const = 0;
  // State at t seconds from the start, 0 ≤ t ≤ DurationS(); consistent
  // derivatives (velocity = d/dt position, etc.) so synthetic IMU integrates back.
  virtual BodyState StateAt(double t_s) const = 0;
};

}  // namespace forestinv::sim
