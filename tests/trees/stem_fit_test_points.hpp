#pragma once
// Synthetic stems for the stem-fit tests: a tapered, possibly leaning circular
// stem seen over part of its circumference, with noise, standing on a plane,
// as a map with the fields label and height_m.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::trees::fit_testing {

inline constexpr double kStemPi = 3.14159265358979323846;

struct SyntheticStem {
  Eigen::Vector3d base_m{0, 0, 0};  // axis point on the ground
  double lean_deg = 0;
  double lean_azimuth_deg = 0;
  double radius_at_bh_m = 0.15;  // at 1.3 m along the axis
  double taper = -0.006;         // radius change per metre along the axis
  double visible_start_deg = 0;  // visible sector around the axis
  double visible_span_deg = 360;
  double noise_m = 0.005;  // 1-σ: per coordinate, or along the line of sight with range_noise
  // LiDAR-like noise: along the line of sight from a far sensor facing the
  // middle of the visible sector, instead of isotropic.
  bool range_noise = false;
  // Elliptical section: 1 − minor/major, same area as the circle of the
  // nominal radius (as the simulator makes them), major axis at this angle
  // from the stem frame's first axis.
  double ellipticity = 0;
  double major_deg = 0;
  int num_points = 4000;  // over length_m
  double length_m = 3.5;
  Eigen::Vector2d ground_slope{0, 0};  // dz/dx, dz/dy of the ground plane through base_m

  Eigen::Vector3d Direction() const {
    const double l = lean_deg * kStemPi / 180, a = lean_azimuth_deg * kStemPi / 180;
    return Eigen::Vector3d(std::sin(l) * std::cos(a), std::sin(l) * std::sin(a), std::cos(l));
  }
  double GroundZ(double x, double y) const {
    return base_m.z() + ground_slope.dot(Eigen::Vector2d(x - base_m.x(), y - base_m.y()));
  }
  double RadiusAt(double s_m) const { return radius_at_bh_m + taper * (s_m - 1.3); }
  // Semi-axes at breast height.
  double Major() const { return radius_at_bh_m / std::sqrt(1 - ellipticity); }
  double Minor() const { return radius_at_bh_m * std::sqrt(1 - ellipticity); }
  // The tape's diameter at breast height: the section's perimeter / π (Ramanujan).
  double TapeDbh() const {
    const double a = Major(), b = Minor(), h = (a - b) * (a - b) / ((a + b) * (a + b));
    return (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
  }
};

// Appends the stem's points (label trunk, height_m above the ground plane).
inline void AddStem(const SyntheticStem& stem, std::mt19937_64* rng, PointCloud* cloud) {
  auto& label = cloud->AddField("label", FieldType::kUInt8);
  auto& height = cloud->AddField("height_m", FieldType::kFloat32);
  const Eigen::Vector3d d = stem.Direction();
  const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - d.x() * d).normalized();
  const Eigen::Vector3d e2 = d.cross(e1);
  std::uniform_real_distribution<double> s_dist(0, stem.length_m);
  std::uniform_real_distribution<double> a_dist(
      stem.visible_start_deg * kStemPi / 180,
      (stem.visible_start_deg + stem.visible_span_deg) * kStemPi / 180);
  std::normal_distribution<double> noise(0, stem.noise_m);
  for (int i = 0; i < stem.num_points; ++i) {
    const double s = s_dist(*rng), a = a_dist(*rng);
    // On the ellipse, at parameter t = a − major (for a circle, the angle a).
    const double major = stem.major_deg * kStemPi / 180, scale = stem.RadiusAt(s) / stem.radius_at_bh_m;
    const Eigen::Vector3d e_major = std::cos(major) * e1 + std::sin(major) * e2;
    const Eigen::Vector3d e_minor = -std::sin(major) * e1 + std::cos(major) * e2;
    Eigen::Vector3d p =
        stem.base_m + s * d +
        scale * (stem.Major() * std::cos(a - major) * e_major + stem.Minor() * std::sin(a - major) * e_minor);
    if (stem.range_noise) {
      const double mid = (stem.visible_start_deg + 0.5 * stem.visible_span_deg) * kStemPi / 180;
      p += noise(*rng) * (std::cos(mid) * e1 + std::sin(mid) * e2);
    } else {
      p += Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
    }
    cloud->xyz.push_back(p);
    label.push_back(static_cast<double>(SemanticClass::kTrunk));
    height.push_back(p.z() - stem.GroundZ(p.x(), p.y()));
  }
}

// Every index of the cloud.
inline std::vector<uint32_t> AllIndices(const PointCloud& cloud) {
  std::vector<uint32_t> idx(cloud.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
  return idx;
}

}  // namespace forestinv::trees::fit_testing
