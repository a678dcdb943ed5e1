#include "forestinv/dem/hillshade.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace forestinv::dem {

HillshadeImage Hillshade(const Raster& dem, double azimuth_deg, double altitude_deg) {
  HillshadeImage image;
  image.width = dem.width;
  image.height = dem.height;
  image.values.assign(dem.values.size(), 0);
  const double az = azimuth_deg * M_PI / 180.0, alt = altitude_deg * M_PI / 180.0;
  // Unit vector towards the sun: east, north, up.
  const Eigen::Vector3d sun(std::sin(az) * std::cos(alt), std::cos(az) * std::cos(alt), std::sin(alt));
  tbb::parallel_for(tbb::blocked_range<int>(0, dem.height), [&](const tbb::blocked_range<int>& rows) {
    for (int r = rows.begin(); r != rows.end(); ++r) {
      for (int c = 0; c < dem.width; ++c) {
        const float centre = dem.At(r, c);
        if (dem.IsNodata(centre)) continue;
        // z(dr, dc) with dr, dc ∈ {−1, 0, 1}; row −1 is to the north.
        const auto z = [&](int dr, int dc) -> double {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || rr >= dem.height || cc < 0 || cc >= dem.width) return centre;
          const float v = dem.At(rr, cc);
          return dem.IsNodata(v) ? centre : v;
        };
        // Horn's weights 1-2-1 across the three rows (columns) of the window.
        const double dz_dx = ((z(-1, 1) + 2 * z(0, 1) + z(1, 1)) - (z(-1, -1) + 2 * z(0, -1) + z(1, -1))) /
                             (8 * dem.cell_size_m);
        const double dz_dy = ((z(-1, -1) + 2 * z(-1, 0) + z(-1, 1)) - (z(1, -1) + 2 * z(1, 0) + z(1, 1))) /
                             (8 * dem.cell_size_m);
        const Eigen::Vector3d normal = Eigen::Vector3d(-dz_dx, -dz_dy, 1.0).normalized();
        const double lit = std::max(0.0, normal.dot(sun));
        // 1..255, keeping 0 for nodata.
        image.values[static_cast<size_t>(r) * dem.width + c] = static_cast<uint8_t>(1 + std::lround(254 * lit));
      }
    }
  });
  return image;
}

}  // namespace forestinv::dem
