#include "forestinv/segment/range_image.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/core/log_messages.hpp"

namespace forestinv::segment {

std::string RangeImageSpec::Describe() const {
  if (rows_from_ring) return fmt::format("{} x {}, rows from ring", rows, cols);
  return fmt::format("{} x {}, elevation {:g}..{:g} deg", rows, cols, elevation_min_deg, elevation_max_deg);
}

bool RangeImageSpec::Check(std::string* why) const {
  // Widths pass three stride-2 stages of the network, so they divide by 8.
  if (rows < 1 || rows > 256) return *why = "rows: must be in 1..256", false;
  if (cols < 8 || cols > 8192 || cols % 8 != 0) return *why = "cols: must be a multiple of 8 in 8..8192", false;
  if (!(elevation_max_deg > elevation_min_deg) || elevation_min_deg < -90 || elevation_max_deg > 90) {
    return *why = "elevation band: must satisfy -90 <= min < max <= 90 (deg)", false;
  }
  return true;
}

size_t RangeImage::FilledPixels() const {
  return static_cast<size_t>(std::count_if(winner.begin(), winner.end(), [](int32_t w) { return w >= 0; }));
}

RangeImage ProjectPoints(const std::vector<Eigen::Vector3f>& xyz, const std::vector<float>& intensity,
                         const std::vector<int>& ring, const RangeImageSpec& spec) {
  std::string why;
  if (!spec.Check(&why)) throw Error("range image: " + why);
  const size_t n = xyz.size();
  if (!intensity.empty() && intensity.size() != n) throw Error("range image: intensity does not match the points");
  if (!ring.empty() && ring.size() != n) throw Error("range image: ring does not match the points");
  RangeImage image;
  image.rows = spec.rows;
  image.cols = spec.cols;
  const size_t pixels = image.Pixels();
  image.channels.assign(kRangeChannels * pixels, 0.0f);
  image.winner.assign(pixels, -1);
  image.pixel.assign(n, -1);
  image.range_m.assign(n, 0.0f);

  const bool by_ring = spec.rows_from_ring && !ring.empty();
  const double elev_min = spec.elevation_min_deg * M_PI / 180.0;
  const double elev_span = (spec.elevation_max_deg - spec.elevation_min_deg) * M_PI / 180.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = xyz[i];
    const float range = p.norm();
    image.range_m[i] = range;
    if (!std::isfinite(range) || range <= 0) continue;
    int row;
    if (by_ring) {
      row = spec.rows - 1 - ring[i];
    } else {
      const double elevation = std::asin(std::clamp(double(p.z()) / range, -1.0, 1.0));
      row = static_cast<int>(std::floor((1.0 - (elevation - elev_min) / elev_span) * spec.rows));
    }
    // A point above or below the band takes the nearest row's pixel for its
    // neighbourhood (back-projection) but cannot be shown by it.
    const bool in_band = row >= 0 && row < spec.rows;
    row = std::clamp(row, 0, spec.rows - 1);
    // Azimuth 0 (+x) in the middle column, increasing column clockwise.
    const double u = 0.5 * (1.0 - std::atan2(double(p.y()), double(p.x())) / M_PI);
    int col = static_cast<int>(std::floor(u * spec.cols));
    col = std::clamp(col, 0, spec.cols - 1);
    const int32_t px = row * spec.cols + col;
    image.pixel[i] = px;
    if (!in_band) continue;
    // The nearest point wins the pixel; ties keep the earlier point, so the
    // image does not depend on anything but the scan's order.
    const int32_t w = image.winner[px];
    if (w < 0 || range < image.range_m[w]) image.winner[px] = static_cast<int32_t>(i);
  }
  for (size_t px = 0; px < pixels; ++px) {
    const int32_t w = image.winner[px];
    if (w < 0) continue;
    const Eigen::Vector3f& p = xyz[w];
    image.channels[kChannelX * pixels + px] = p.x();
    image.channels[kChannelY * pixels + px] = p.y();
    image.channels[kChannelZ * pixels + px] = p.z();
    image.channels[kChannelRange * pixels + px] = image.range_m[w];
    image.channels[kChannelIntensity * pixels + px] = intensity.empty() ? 0.0f : intensity[w];
    image.channels[kChannelMask * pixels + px] = 1.0f;
  }
  return image;
}

RangeImage ProjectScan(const PointCloud& scan, const RangeImageSpec& spec) {
  std::vector<Eigen::Vector3f> xyz(scan.size());
  for (size_t i = 0; i < scan.size(); ++i) xyz[i] = scan.xyz[i].cast<float>();
  std::vector<float> intensity;
  if (const PointField* f = scan.FindField(fields::kIntensity)) intensity.assign(f->values.begin(), f->values.end());
  std::vector<int> ring;
  if (spec.rows_from_ring) {
    if (const PointField* f = scan.FindField(fields::kRing)) {
      ring.reserve(scan.size());
      for (double v : f->values) ring.push_back(static_cast<int>(v));
    }
  }
  return ProjectPoints(xyz, intensity, ring, spec);
}

}  // namespace forestinv::segment
