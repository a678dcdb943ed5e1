#pragma once
// Synthetic labelled, height-normalised maps for the clustering tests: stems as
// cylinder surfaces (vertical or leaning, whole or seen from one side) with
// Gaussian noise, and clutter, over flat ground at z = ground_z_m, from a seeded
// generator. Every point gets "label", "height_m" and the "truth" field: the
// index of the cylinder it was drawn from, or −1.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "forestinv/core/point_cloud.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::trees::cluster_testing {

inline constexpr double kPi = 3.14159265358979323846;

inline PointCloud EmptyMap() {
  PointCloud map;
  map.AddField("label", FieldType::kUInt8);
  map.AddField("height_m", FieldType::kFloat32);
  map.AddField("truth", FieldType::kInt32);
  return map;
}

inline void AddPoint(PointCloud* map, const Eigen::Vector3d& p, SemanticClass label, double ground_z_m, int truth) {
  map->xyz.push_back(p);
  map->FindField("label")->values.push_back(static_cast<double>(label));
  map->FindField("height_m")->values.push_back(p.z() - ground_z_m);
  map->FindField("truth")->values.push_back(truth);
}

struct Cylinder {
  Eigen::Vector3d base_m = Eigen::Vector3d::Zero();  // axis point at the ground
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, up
  double radius_m = 0.1;
  double height_from_m = 0.0, height_to_m = 3.0;     // heights above ground covered (vertical)
  double arc_start_deg = 0, arc_span_deg = 360;      // the part of the circumference seen
  double density_per_m2 = 2000;
  double noise_m = 0.005;

  // The axis point at height h above the base.
  Eigen::Vector3d AxisAt(double h) const { return base_m + axis * (h / axis.z()); }
};

// Surface points of `c`, drawn uniformly in height and in the seen arc.
inline void AddCylinder(PointCloud* map, const Cylinder& c, int truth, std::mt19937_64* rng,
                        double ground_z_m = 0.0) {
  const Eigen::Vector3d ref = std::abs(c.axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = c.axis.cross(ref).cross(c.axis).normalized();
  const Eigen::Vector3d v = c.axis.cross(u);
  const double length = (c.height_to_m - c.height_from_m) / c.axis.z();
  const double area = length * c.radius_m * c.arc_span_deg * kPi / 180;
  const int n = static_cast<int>(area * c.density_per_m2);
  std::uniform_real_distribution<double> h(c.height_from_m, c.height_to_m);
  std::uniform_real_distribution<double> a(c.arc_start_deg * kPi / 180, (c.arc_start_deg + c.arc_span_deg) * kPi / 180);
  std::normal_distribution<double> noise(0.0, c.noise_m);
  for (int i = 0; i < n; ++i) {
    const double angle = a(*rng);
    const Eigen::Vector3d noisy(noise(*rng), noise(*rng), noise(*rng));
    const Eigen::Vector3d p = c.AxisAt(h(*rng)) + c.radius_m * (std::cos(angle) * u + std::sin(angle) * v) + noisy;
    AddPoint(map, p + Eigen::Vector3d(0, 0, ground_z_m), SemanticClass::kTrunk, ground_z_m, truth);
  }
}

// `n` points uniform in the box [lo, hi] with `label`.
inline void AddClutter(PointCloud* map, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n,
                       SemanticClass label, std::mt19937_64* rng, double ground_z_m = 0.0) {
  std::uniform_real_distribution<double> x(lo.x(), hi.x()), y(lo.y(), hi.y()), z(lo.z(), hi.z());
  for (int i = 0; i < n; ++i) {
    AddPoint(map, Eigen::Vector3d(x(*rng), y(*rng), z(*rng) + ground_z_m), label, ground_z_m, -1);
  }
}

// The unit vector leaning `lean_deg` from vertical towards azimuth `azimuth_deg`.
inline Eigen::Vector3d Leaning(double lean_deg, double azimuth_deg) {
  const double l = lean_deg * kPi / 180, a = azimuth_deg * kPi / 180;
  return Eigen::Vector3d(std::sin(l) * std::cos(a), std::sin(l) * std::sin(a), std::cos(l));
}

}  // namespace forestinv::trees::cluster_testing
