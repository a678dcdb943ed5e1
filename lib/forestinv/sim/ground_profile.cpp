#include "forestinv/sim/ground_profile.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "forestinv/sim/sequence_filter.hpp"

namespace forestinv::sim {

GroundProfile::GroundProfile(const PlannedPath& path,
                             const std::function<double(double, double)>& ground_height_m,
                             const GroundFootprint& footprint) {
  const double length = path.LengthM();
  const long n = std::max(3L, std::lround(length / footprint.sample_spacing_m));
  const double step = length / static_cast<double>(n);
  // Open paths are sampled 4σ past both ends (along the end tangents, where
  // the path spline continues straight), so the smoothing window is whole
  // everywhere on [0, length].
  const long pad =
      path.closed ? 0 : static_cast<long>(std::ceil(4 * footprint.smoothing_sigma_m / step)) + 1;
  const long first = -pad, last = path.closed ? n - 1 : n + pad;
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(static_cast<size_t>(last - first + 1));
  for (long k = first; k <= last; ++k) {
    const UniformCubicSpline<2>::Sample p = path.xy_of_s.Evaluate(k * step);
    const Eigen::Vector2d along = p.d1.normalized();
    const Eigen::Vector2d left(-along.y(), along.x());
    auto height = [&](const Eigen::Vector2d& xy) { return ground_height_m(xy.x(), xy.y()); };
    const Eigen::Vector2d half_base = 0.5 * footprint.wheelbase_m * along;
    const Eigen::Vector2d half_track = 0.5 * footprint.track_m * left;
    const double pitch = std::atan2(height(p.value + half_base) - height(p.value - half_base),
                                    footprint.wheelbase_m);
    // The cross slope measured horizontally, tan(φ) = g_left, would tilt the
    // pitched body's y axis out of the ground plane; for a plane z = g·xy the
    // body y axis lies in it when tan(φ) = g_left·cos(pitch).
    const double cross_slope =
        (height(p.value + half_track) - height(p.value - half_track)) / footprint.track_m;
    const double roll = std::atan(cross_slope * std::cos(pitch));
    samples.emplace_back(height(p.value), pitch, roll);
  }
  samples = GaussianSmooth(samples, footprint.smoothing_sigma_m / step, path.closed);
  s_offset_m_ = pad * step;
  profile_ = UniformCubicSpline<3>(std::move(samples), step, path.closed);
}

}  // namespace forestinv::sim
