#include "forestinv/sim/stem_axis.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace forestinv::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStep = 0.01;  // arc-length table step (m); trapezoid error ~1e-9 m

}  // namespace

StemAxis::StemAxis(const Eigen::Vector3d& base_m, const Eigen::Vector3d& direction, double length_m,
                   double sweep_m, const Eigen::Vector3d& sweep_direction)
    : base_m_(base_m), direction_(direction.normalized()), length_m_(length_m), sweep_m_(sweep_m) {
  Eigen::Vector3d side = sweep_direction - sweep_direction.dot(direction_) * direction_;
  if (side.norm() < 1e-9) side = direction_.unitOrthogonal();
  sweep_direction_ = side.normalized();
  const int n = std::max(1, static_cast<int>(std::ceil(length_m_ / kStep)));
  arc_table_.resize(n + 1, 0.0);
  const double h = length_m_ / n;
  for (int k = 1; k <= n; ++k) {
    const double s0 = std::hypot(1.0, BowSlope((k - 1) * h));
    const double s1 = std::hypot(1.0, BowSlope(k * h));
    arc_table_[k] = arc_table_[k - 1] + 0.5 * h * (s0 + s1);
  }
}

// A raised-cosine bow: zero offset and zero slope at the ground and the top,
// largest at mid-length, so the stem leaves the ground along its lean.
double StemAxis::Bow(double t) const {
  if (t <= 0 || t >= length_m_) return 0.0;
  return sweep_m_ * 0.5 * (1.0 - std::cos(2 * kPi * t / length_m_));
}

double StemAxis::BowSlope(double t) const {
  if (t <= 0 || t >= length_m_) return 0.0;
  return sweep_m_ * kPi / length_m_ * std::sin(2 * kPi * t / length_m_);
}

Eigen::Vector3d StemAxis::PointAt(double t) const {
  return base_m_ + t * direction_ + Bow(t) * sweep_direction_;
}

Eigen::Vector3d StemAxis::TangentAt(double t) const {
  return (direction_ + BowSlope(t) * sweep_direction_).normalized();
}

double StemAxis::ArcLengthAt(double t) const {
  if (t <= 0) return t;
  const int n = static_cast<int>(arc_table_.size()) - 1;
  const double h = length_m_ / n;
  if (t >= length_m_) return arc_table_.back() + (t - length_m_);
  const int k = std::min(n - 1, static_cast<int>(t / h));
  // Linear between table nodes: |dp/dt| varies by < 1e-4 across a step.
  const double f = (t - k * h) / h;
  return arc_table_[k] + f * (arc_table_[k + 1] - arc_table_[k]);
}

double StemAxis::ParamAtArcLength(double s_m) const {
  if (s_m <= 0) return s_m;
  if (s_m >= arc_table_.back()) return length_m_ + (s_m - arc_table_.back());
  const int n = static_cast<int>(arc_table_.size()) - 1;
  const double h = length_m_ / n;
  const auto it = std::upper_bound(arc_table_.begin(), arc_table_.end(), s_m);
  const int k = std::clamp(static_cast<int>(it - arc_table_.begin()) - 1, 0, n - 1);
  const double f = (s_m - arc_table_[k]) / (arc_table_[k + 1] - arc_table_[k]);
  return (k + f) * h;
}

double StemAxis::ParamAtHeight(double height_m) const {
  // Newton on z(t) − base z = height; the bow changes z only slightly.
  double t = height_m / std::max(direction_.z(), 1e-6);
  for (int i = 0; i < 4; ++i) {
    const double dz = PointAt(t).z() - base_m_.z() - height_m;
    const double slope = direction_.z() + BowSlope(t) * sweep_direction_.z();
    t -= dz / std::max(slope, 1e-6);
  }
  return t;
}

}  // namespace forestinv::sim
