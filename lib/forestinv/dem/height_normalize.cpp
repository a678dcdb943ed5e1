#include "forestinv/dem/height_normalize.hpp"

#include <tbb/parallel_for.h>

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

}  // namespace forestinv::dem
