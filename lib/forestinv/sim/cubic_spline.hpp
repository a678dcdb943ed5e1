#pragma once
// Interpolating cubic spline on uniformly spaced knots, periodic (closed
// curves, loop paths) or natural (open curves). It is C2: value, first and
// second derivative are continuous, which is what makes a platform's velocity
// and acceleration continuous. Derivatives are analytic (the spline's own),
// so d/du of the value equals the returned first derivative to rounding.
#include <Eigen/Core>
#include <vector>

namespace forestinv::sim {

template <int D>
class UniformCubicSpline {
 public:
  using Vec = Eigen::Matrix<double, D, 1>;
  struct Sample {
    Vec value = Vec::Zero();
    Vec d1 = Vec::Zero();  // d/du
    Vec d2 = Vec::Zero();  // d²/du²
  };

  UniformCubicSpline() = default;
  // Knot k sits at u = k·spacing. Closed: `values` is one period without the
  // repeated first point (≥ 3 values), period = size·spacing. Open: natural end
  // conditions (zero second derivative), domain [0, (size-1)·spacing]
  // (≥ 2 values). Throws Error on too few values or spacing ≤ 0.
  UniformCubicSpline(std::vector<Vec> values, double spacing, bool closed);

  // Closed: u is wrapped into the period. Open: beyond either end the spline
  // continues as its end tangent line, which keeps it C2 there because the
  // natural end has zero second derivative.
  Sample Evaluate(double u) const;

  bool Closed() const { return closed_; }
  double Spacing() const { return spacing_; }
  // Period (closed) or domain length (open).
  double Length() const { return length_; }
  const std::vector<Vec>& Knots() const { return values_; }

 private:
  Sample OnInterval(size_t i, double t) const;  // knot i to i+1, t in [0, 1]

  std::vector<Vec> values_;
  std::vector<Vec> second_;  // second derivative at each knot
  double spacing_ = 1.0;
  double length_ = 0.0;
  bool closed_ = false;
};

extern template class UniformCubicSpline<1>;
extern template class UniformCubicSpline<2>;
extern template class UniformCubicSpline<3>;

}  // namespace forestinv::sim
