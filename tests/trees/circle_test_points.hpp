#pragma once
// Synthetic stem slices for the circle-fit tests: points on an arc (or an
// ellipse) with isotropic Gaussian noise, from a seeded generator.
#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

namespace forestinv::trees::circle_testing {

inline constexpr double kPi = 3.14159265358979323846;

// n points at uniform random angles in [start, start + span] on the circle
// (centre, r), each moved by N(0, σ²) in x and y.
inline std::vector<Eigen::Vector2d> NoisyArc(const Eigen::Vector2d& centre, double r, double start_deg,
                                             double span_deg, int n, double sigma_m, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> angle(start_deg * kPi / 180, (start_deg + span_deg) * kPi / 180);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = angle(*rng);
    out.emplace_back(centre.x() + r * std::cos(a) + noise(*rng), centre.y() + r * std::sin(a) + noise(*rng));
  }
  return out;
}

}  // namespace forestinv::trees::circle_testing
