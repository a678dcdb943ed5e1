#include "forestinv/dem/height_normalize.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <cmath>
#include <utility>

namespace forestinv::dem {

std::vector<double> HeightAboveGround(const std::vector<Eigen::Vector3d>& points, const Raster& dem) {
  std::vector<double> height(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      // Sample is NaN outside the raster or next to nodata, and NaN propagates.
      height[i] = points[i].z() - dem.Sample(points[i].x(), points[i].y());
    }
  });
  return height;
}

std::vector<double> HeightAboveGround(const PointCloud& cloud, const Raster& dem) {
  return HeightAboveGround(cloud.xyz, dem);
}

Raster ExtendIntoNodata(const Raster& dem, double max_distance_m, size_t* filled_cells) {
  constexpr int kWindow = 2;
  Raster out = dem;
  size_t filled = 0;
  const int rings = dem.cell_size_m > 0 ? static_cast<int>(std::floor(max_distance_m / dem.cell_size_m)) : 0;
  std::vector<std::pair<size_t, float>> ring;
  for (int r = 0; r < rings; ++r) {
    ring.clear();
    for (int row = 0; row < out.height; ++row) {
      for (int col = 0; col < out.width; ++col) {
        if (!out.IsNodata(out.At(row, col))) continue;
        // A least-squares plane through the known cells of the 5 × 5 window
        // (a linear surface continues exactly); their mean when they are too
        // few or collinear for a plane.
        Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
        Eigen::Vector3d atb = Eigen::Vector3d::Zero();
        double sum = 0;
        int n = 0, adjacent = 0;
        for (int dr = -kWindow; dr <= kWindow; ++dr) {
          for (int dc = -kWindow; dc <= kWindow; ++dc) {
            const int rr = row + dr, cc = col + dc;
            if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= out.height || cc >= out.width) continue;
            const float v = out.At(rr, cc);
            if (out.IsNodata(v)) continue;
            const Eigen::Vector3d a(dc, dr, 1.0);
            ata += a * a.transpose();
            atb += a * v;
            sum += v;
            ++n;
            adjacent += std::abs(dr) <= 1 && std::abs(dc) <= 1 ? 1 : 0;
          }
        }
        if (adjacent == 0) continue;  // not on this ring's front yet
        double value = sum / n;
        Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
        if (n >= 3 && ldlt.info() == Eigen::Success && std::abs(ata.determinant()) > 1e-6 * n * n * n) {
          value = ldlt.solve(atb)(2);  // the plane at the cell itself (offset 0, 0)
        }
        ring.emplace_back(static_cast<size_t>(row) * out.width + col, static_cast<float>(value));
      }
    }
    if (ring.empty()) break;
    // The whole ring at once, so the result does not depend on the scan order.
    for (const auto& [index, value] : ring) out.values[index] = value;
    filled += ring.size();
  }
  if (filled_cells != nullptr) *filled_cells = filled;
  return out;
}

}  // namespace forestinv::dem
