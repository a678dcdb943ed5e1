#include "forestinv/trees/ransac_circle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace forestinv::trees {

namespace {

// Hypotheses drawn even when the first ones already look perfect: three
// neighbouring points on a noisy arc can give a circle that collects many
// inliers without being the best one, and a few dozen more cost microseconds.
constexpr int kMinHypotheses = 30;

// SplitMix64 (Steele, Lea & Flood 2014): a tiny generator with a fixed output
// sequence on every platform, unlike std::uniform_int_distribution.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    state_ += 0x9E3779B97F4A7C15ull;
    uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) by the multiply-shift map (Lemire 2019) of the top 32 bits.
  int Below(int n) { return static_cast<int>(((Next() >> 32) * static_cast<uint64_t>(n)) >> 32); }

 private:
  uint64_t state_;
};

}  // namespace

bool CircleThroughThreePoints(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                              Eigen::Vector2d* centre_m, double* radius_m) {
  // The centre is where the perpendicular bisectors of ab and ac meet; with a
  // at the origin that is a 2×2 linear system whose determinant is twice the
  // signed area of the triangle.
  const Eigen::Vector2d u = b - a, v = c - a;
  const double det = 2.0 * (u.x() * v.y() - u.y() * v.x());
  const double uu = u.squaredNorm(), vv = v.squaredNorm();
  // Nearly collinear: the triangle's area is tiny next to its side lengths.
  if (!(std::abs(det) > 1e-9 * std::sqrt(uu * vv))) return false;
  const Eigen::Vector2d centre((v.y() * uu - u.y() * vv) / det, (u.x() * vv - v.x() * uu) / det);
  *centre_m = a + centre;
  *radius_m = centre.norm();
  return true;
}

std::vector<int> CircleInliers(const std::vector<Eigen::Vector2d>& points_m, const Eigen::Vector2d& centre_m,
                               double radius_m, double threshold_m) {
  std::vector<int> inliers;
  for (size_t i = 0; i < points_m.size(); ++i) {
    if (std::abs((points_m[i] - centre_m).norm() - radius_m) <= threshold_m) {
      inliers.push_back(static_cast<int>(i));
    }
  }
  return inliers;
}

RansacCircle FindCircleRansac(const std::vector<Eigen::Vector2d>& points_m,
                              const config::FitDbhOptions& options, uint64_t seed) {
  RansacCircle best;
  const int n = static_cast<int>(points_m.size());
  if (n < 3) return best;
  SplitMix64 rng(seed);
  const double t = options.ransac_threshold_m;
  const double t2 = t * t;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_count = 0;
  int needed = options.ransac_iterations;
  for (int h = 0; h < needed && h < options.ransac_iterations; ++h) {
    ++best.hypotheses;
    const int i = rng.Below(n);
    int j = rng.Below(n - 1);
    if (j >= i) ++j;
    int k = rng.Below(n - 2);
    // Map k onto [0, n) without i and j.
    const int lo = std::min(i, j), hi = std::max(i, j);
    if (k >= lo) ++k;
    if (k >= hi) ++k;
    Eigen::Vector2d centre;
    double radius = 0;
    if (!CircleThroughThreePoints(points_m[i], points_m[j], points_m[k], &centre, &radius)) continue;
    if (radius < options.min_radius_m || radius > options.max_radius_m) continue;
    double cost = 0;
    int count = 0;
    for (const auto& p : points_m) {
      const double d = (p - centre).norm() - radius;
      const double d2 = d * d;
      if (d2 <= t2) {
        cost += d2;
        ++count;
      } else {
        cost += t2;
      }
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_count = count;
      best.found = true;
      best.centre_m = centre;
      best.radius_m = radius;
      // Hypotheses needed so that one all-inlier triple is drawn with the
      // requested confidence, given the inlier share seen so far.
      const double w = static_cast<double>(best_count) / n;
      const double all_inliers = w * w * w;
      if (all_inliers >= 1.0) {
        needed = kMinHypotheses;
      } else if (all_inliers > 0) {
        const double m = std::log(1.0 - options.ransac_confidence) / std::log(1.0 - all_inliers);
        needed = static_cast<int>(std::min<double>(options.ransac_iterations, std::ceil(m)));
      }
      needed = std::max(needed, kMinHypotheses);
    }
  }
  if (best.found) {
    best.inliers = CircleInliers(points_m, best.centre_m, best.radius_m, t);
    if (best.inliers.size() < 3) best.found = false;
  }
  return best;
}

}  // namespace forestinv::trees
