#pragma once
// Gaussian noise for the simulator's sensor error models.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

namespace forestinv::sim {

// Standard normal draws by the Box–Muller transform on mt19937_64 bits: the
// sequence is the same on every standard library (std::normal_distribution's
// algorithm is implementation-defined).
class NormalSource {
 public:
  explicit NormalSource(uint64_t seed) : rng_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1] so the log is finite; u2 in [0, 1).
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 6.283185307179586 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }
  Eigen::Vector3d Next3(double sigma) {
    const double x = Next(), y = Next(), z = Next();
    return sigma * Eigen::Vector3d(x, y, z);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace forestinv::sim
