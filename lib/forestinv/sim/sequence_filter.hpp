#pragma once
// Gaussian smoothing of a uniformly sampled sequence (points along a path,
// ground heights along it). Used to give a path of lines and arcs a
// continuous curvature, and to low-pass the ground a wheel or a foot follows.
#include <algorithm>
#include <cmath>
#include <vector>

namespace forestinv::sim {

// Convolves `values` with a Gaussian of standard deviation `sigma_samples`
// (in samples), truncated at 4 sigma. Closed: the sequence is one period and
// wraps around. Open: near the ends the window shrinks symmetrically, so the
// end values stay put and a straight (linear) run stays exactly straight.
// T needs T + T and T * double (double, Eigen vectors).
template <class T>
std::vector<T> GaussianSmooth(const std::vector<T>& values, double sigma_samples, bool closed) {
  const long n = static_cast<long>(values.size());
  if (n == 0 || !(sigma_samples > 0)) return values;
  long half = static_cast<long>(std::ceil(4.0 * sigma_samples));
  if (closed) half = std::min(half, (n - 1) / 2);
  std::vector<double> kernel(static_cast<size_t>(half) + 1);
  for (long k = 0; k <= half; ++k) {
    kernel[static_cast<size_t>(k)] =
        std::exp(-0.5 * static_cast<double>(k * k) / (sigma_samples * sigma_samples));
  }
  std::vector<T> out(values.size());
  for (long i = 0; i < n; ++i) {
    const long reach = closed ? half : std::min({half, i, n - 1 - i});
    T sum = values[static_cast<size_t>(i)] * kernel[0];
    double weight = kernel[0];
    for (long k = 1; k <= reach; ++k) {
      const long before = closed ? (i - k + n) % n : i - k;
      const long after = closed ? (i + k) % n : i + k;
      const double w = kernel[static_cast<size_t>(k)];
      sum = sum + (values[static_cast<size_t>(before)] + values[static_cast<size_t>(after)]) * w;
      weight += 2.0 * w;
    }
    out[static_cast<size_t>(i)] = sum * (1.0 / weight);
  }
  return out;
}

}  // namespace forestinv::sim
