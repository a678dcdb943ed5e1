#pragma once
// Random points in a slab for the map-structure tests: x and y uniform in
// ±extent_m, z in ±z_fraction·extent_m (a scan's map is wider than tall).
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

namespace forestinv::odometry::testing {

inline std::vector<Eigen::Vector3f> RandomSlab(size_t n, float extent_m, float z_fraction, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent_m, extent_m);
  std::vector<Eigen::Vector3f> points(n);
  for (auto& p : points) p = Eigen::Vector3f(u(rng), u(rng), z_fraction * u(rng));
  return points;
}

}  // namespace forestinv::odometry::testing
