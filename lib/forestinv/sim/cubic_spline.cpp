#include "forestinv/sim/cubic_spline.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {

namespace {

// Thomas algorithm for a tridiagonal system with unit off-diagonals and
// diagonal `diag`; the right-hand side is overwritten with the solution.
template <class Vec>
void SolveUnitTridiagonal(const std::vector<double>& diag, std::vector<Vec>* rhs) {
  const size_t n = diag.size();
  std::vector<double> c_prime(n);
  std::vector<Vec>& r = *rhs;
  c_prime[0] = 1.0 / diag[0];
  r[0] = r[0] * c_prime[0];
  for (size_t i = 1; i < n; ++i) {
    const double m = diag[i] - c_prime[i - 1];
    c_prime[i] = 1.0 / m;
    r[i] = (r[i] - r[i - 1]) * c_prime[i];
  }
  for (size_t i = n - 1; i-- > 0;) r[i] -= c_prime[i] * r[i + 1];
}

// Uniform-knot cubic spline moments: M[i-1] + 4 M[i] + M[i+1] = 6/h² Δ²y[i]
// (Numerical Recipes, 3rd ed., §3.3, with equal spacing).
template <class Vec>
Vec SecondDifference(const std::vector<Vec>& y, size_t prev, size_t i, size_t next, double h) {
  return (y[next] - 2.0 * y[i] + y[prev]) * (6.0 / (h * h));
}

template <class Vec>
std::vector<Vec> NaturalMoments(const std::vector<Vec>& y, double h) {
  const size_t n = y.size();
  std::vector<Vec> moments(n, Vec::Zero());
  if (n < 3) return moments;  // a straight segment
  std::vector<Vec> rhs(n - 2);
  for (size_t i = 1; i + 1 < n; ++i) rhs[i - 1] = SecondDifference(y, i - 1, i, i + 1, h);
  SolveUnitTridiagonal(std::vector<double>(n - 2, 4.0), &rhs);
  for (size_t i = 1; i + 1 < n; ++i) moments[i] = rhs[i - 1];
  return moments;
}

// The cyclic system has ones in the two corners; Sherman–Morrison turns it
// into two ordinary tridiagonal solves (Press et al., Numerical Recipes §2.7):
// A = B + u vᵀ with u = (γ, 0, …, 1), v = (1, 0, …, 1/γ), γ = −4.
template <class Vec>
std::vector<Vec> PeriodicMoments(const std::vector<Vec>& y, double h) {
  const size_t n = y.size();
  std::vector<Vec> rhs(n);
  for (size_t i = 0; i < n; ++i) rhs[i] = SecondDifference(y, (i + n - 1) % n, i, (i + 1) % n, h);
  const double gamma = -4.0;
  std::vector<double> diag(n, 4.0);
  diag[0] = 4.0 - gamma;
  diag[n - 1] = 4.0 - 1.0 / gamma;
  SolveUnitTridiagonal(diag, &rhs);
  std::vector<Eigen::Matrix<double, 1, 1>> z(n, Eigen::Matrix<double, 1, 1>::Zero());
  z[0](0) = gamma;
  z[n - 1](0) = 1.0;
  SolveUnitTridiagonal(diag, &z);
  const double v_dot_z = z[0](0) + z[n - 1](0) / gamma;
  const Vec v_dot_y = rhs[0] + rhs[n - 1] / gamma;
  const Vec factor = v_dot_y / (1.0 + v_dot_z);
  for (size_t i = 0; i < n; ++i) rhs[i] -= z[i](0) * factor;
  return rhs;
}

}  // namespace

template <int D>
UniformCubicSpline<D>::UniformCubicSpline(std::vector<Vec> values, double spacing, bool closed)
    : values_(std::move(values)), spacing_(spacing), closed_(closed) {
  const size_t min_values = closed_ ? 3 : 2;
  if (!(spacing_ > 0) || values_.size() < min_values) {
    throw Error("UniformCubicSpline: need spacing > 0 and at least " + std::to_string(min_values) +
                " values (got " + std::to_string(values_.size()) + ")");
  }
  const size_t n = values_.size();
  length_ = spacing_ * static_cast<double>(closed_ ? n : n - 1);
  second_ = closed_ ? PeriodicMoments(values_, spacing_) : NaturalMoments(values_, spacing_);
}

template <int D>
typename UniformCubicSpline<D>::Sample UniformCubicSpline<D>::Evaluate(double u) const {
  const size_t n = values_.size();
  if (closed_) {
    double wrapped = std::fmod(u, length_);
    if (wrapped < 0) wrapped += length_;
    const double x = wrapped / spacing_;
    const size_t i = std::min(static_cast<size_t>(x), n - 1);
    return OnInterval(i, x - static_cast<double>(i));
  }
  if (u <= 0 || u >= length_) {
    // Tangent-line continuation from the nearer end (second derivative zero).
    const bool at_start = u <= 0;
    Sample out = at_start ? OnInterval(0, 0.0) : OnInterval(n - 2, 1.0);
    out.value += out.d1 * (u - (at_start ? 0.0 : length_));
    out.d2.setZero();
    return out;
  }
  const double x = u / spacing_;
  const size_t i = std::min(static_cast<size_t>(x), n - 2);
  return OnInterval(i, x - static_cast<double>(i));
}

template <int D>
typename UniformCubicSpline<D>::Sample UniformCubicSpline<D>::OnInterval(size_t i, double t) const {
  const size_t j = (i + 1) % values_.size();
  const double h = spacing_;
  const double s = 1.0 - t;
  const Vec& y0 = values_[i];
  const Vec& y1 = values_[j];
  const Vec& m0 = second_[i];
  const Vec& m1 = second_[j];
  // Moment form of the cubic on one interval (Numerical Recipes, 3rd ed., §3.3).
  Sample out;
  out.value = s * y0 + t * y1 + (h * h / 6.0) * ((s * s * s - s) * m0 + (t * t * t - t) * m1);
  out.d1 = (y1 - y0) / h + (h / 6.0) * ((1.0 - 3.0 * s * s) * m0 + (3.0 * t * t - 1.0) * m1);
  out.d2 = s * m0 + t * m1;
  return out;
}

template class UniformCubicSpline<1>;
template class UniformCubicSpline<2>;
template class UniformCubicSpline<3>;

}  // namespace forestinv::sim
