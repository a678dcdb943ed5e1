#pragma once
// Hand-built scenes and trajectories for the ray caster, LiDAR model and
// survey simulation tests: a flat ground grid, meshed vertical cylinders and
// simple analytic motions whose poses the tests can check points against.
#include <Eigen/Geometry>
#include <cmath>

#include "forestinv/sim/scene_geometry.hpp"
#include "forestinv/sim/trajectory.hpp"

namespace forestinv::sim::testing {

inline constexpr double kPi = 3.14159265358979323846;

// Square grid of cells × cells quads (two triangles each) at height z_m,
// centred on the origin, sharing vertices like a terrain mesh.
inline void AddGroundGrid(SceneGeometry* g, float z_m, float half_size_m, int cells, uint32_t tag) {
  const int first = static_cast<int>(g->vertices.size());
  const float step = 2 * half_size_m / static_cast<float>(cells);
  for (int j = 0; j <= cells; ++j) {
    for (int i = 0; i <= cells; ++i) {
      g->AddVertex({-half_size_m + step * i, -half_size_m + step * j, z_m});
    }
  }
  const auto at = [&](int i, int j) { return first + j * (cells + 1) + i; };
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      g->AddIndexedTriangle(at(i, j), at(i + 1, j), at(i + 1, j + 1), tag);
      g->AddIndexedTriangle(at(i, j), at(i + 1, j + 1), at(i, j + 1), tag);
    }
  }
}

// Closed-side vertical cylinder (no caps) around (x, y) from z0 to z1,
// approximated by `segments` flat facets and `rows` rows of quads.
inline void AddVerticalCylinder(SceneGeometry* g, const Eigen::Vector2f& centre, float radius_m,
                                float z0_m, float z1_m, int segments, int rows, uint32_t tag) {
  const int first = static_cast<int>(g->vertices.size());
  for (int r = 0; r <= rows; ++r) {
    const float z = z0_m + (z1_m - z0_m) * static_cast<float>(r) / static_cast<float>(rows);
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * kPi * s / segments;
      g->AddVertex({centre.x() + radius_m * static_cast<float>(std::cos(a)),
                    centre.y() + radius_m * static_cast<float>(std::sin(a)), z});
    }
  }
  const auto at = [&](int s, int r) { return first + r * segments + (s % segments); };
  for (int r = 0; r < rows; ++r) {
    for (int s = 0; s < segments; ++s) {
      g->AddIndexedTriangle(at(s, r), at(s + 1, r), at(s + 1, r + 1), tag);
      g->AddIndexedTriangle(at(s, r), at(s + 1, r + 1), at(s, r + 1), tag);
    }
  }
}

// Distance from a facetted cylinder's axis to its facet planes (the inradius):
// a point on the mesh lies between this and the vertex radius.
inline double FacetInradius(double radius_m, int segments) {
  return radius_m * std::cos(kPi / segments);
}

// Body moving at constant velocity from `start` while yawing at a constant
// rate; derivatives are exact.
class UniformMotion : public Trajectory {
 public:
  UniformMotion(double duration_s, const Eigen::Vector3d& start_m,
                const Eigen::Vector3d& velocity_m_s, double yaw_rate_rad_s)
      : duration_s_(duration_s),
        start_m_(start_m),
        velocity_m_s_(velocity_m_s),
        yaw_rate_rad_s_(yaw_rate_rad_s) {}

  double DurationS() const override { return duration_s_; }
  BodyState StateAt(double t_s) const override {
    BodyState s;
    s.world_from_body.linear() =
        Eigen::AngleAxisd(yaw_rate_rad_s_ * t_s, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.world_from_body.translation() = start_m_ + velocity_m_s_ * t_s;
    s.velocity_world_m_s = velocity_m_s_;
    s.angular_velocity_body_rad_s = Eigen::Vector3d(0, 0, yaw_rate_rad_s_);
    return s;
  }

 private:
  double duration_s_;
  Eigen::Vector3d start_m_;
  Eigen::Vector3d velocity_m_s_;
  double yaw_rate_rad_s_;
};

// Body circling `centre` at radius_m with angular rate omega, always facing
// along its direction of travel.
class OrbitMotion : public Trajectory {
 public:
  OrbitMotion(double duration_s, const Eigen::Vector3d& centre_m, double radius_m,
              double omega_rad_s)
      : duration_s_(duration_s), centre_m_(centre_m), radius_m_(radius_m), omega_(omega_rad_s) {}

  double DurationS() const override { return duration_s_; }
  BodyState StateAt(double t_s) const override {
    const double a = omega_ * t_s;
    BodyState s;
    s.world_from_body.linear() =
        Eigen::AngleAxisd(a + kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.world_from_body.translation() =
        centre_m_ + radius_m_ * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    s.velocity_world_m_s = radius_m_ * omega_ * Eigen::Vector3d(-std::sin(a), std::cos(a), 0);
    s.accel_world_m_s2 =
        -radius_m_ * omega_ * omega_ * Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    s.angular_velocity_body_rad_s = Eigen::Vector3d(0, 0, omega_);
    return s;
  }

 private:
  double duration_s_;
  Eigen::Vector3d centre_m_;
  double radius_m_;
  double omega_;
};

}  // namespace forestinv::sim::testing
