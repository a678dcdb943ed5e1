#include "forestinv/segment/knn_backproject.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {

PointClasses BackProject(const RangeImage& image, const std::vector<int8_t>& pixel_class,
                         const std::vector<float>& pixel_confidence, int num_classes,
                         const BackProjectOptions& options) {
  if (pixel_class.size() != image.Pixels() || pixel_confidence.size() != image.Pixels()) {
    throw Error("back-projection: pixel labels do not match the range image");
  }
  if (options.window < 1 || options.window % 2 == 0 || options.k < 1 || !(options.cutoff_m > 0)) {
    throw Error("back-projection: window must be odd and positive, k >= 1, cutoff > 0");
  }
  constexpr int kMaxClasses = 16;
  if (num_classes < 1 || num_classes > kMaxClasses) throw Error("back-projection: 1..16 classes");
  const size_t n = image.pixel.size();
  PointClasses out;
  out.cls.assign(n, -1);
  out.confidence.assign(n, 0.0f);
  const int half = options.window / 2;
  const int rows = image.rows, cols = image.cols;
  const size_t pixels = image.Pixels();
  const float* range_channel = image.channels.data() + kChannelRange * pixels;

  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const tbb::blocked_range<size_t>& block) {
    std::vector<std::pair<float, int32_t>> candidates;
    candidates.reserve(static_cast<size_t>(options.window * options.window));
    for (size_t i = block.begin(); i != block.end(); ++i) {
      const int32_t px = image.pixel[i];
      if (px < 0) continue;
      const int r0 = px / cols, c0 = px % cols;
      const float range = image.range_m[i];
      candidates.clear();
      // The window's pixel nearest in range, for a point none is near enough to.
      float nearest_diff = std::numeric_limits<float>::infinity();
      int32_t nearest = -1;
      for (int dr = -half; dr <= half; ++dr) {
        const int r = r0 + dr;
        if (r < 0 || r >= rows) continue;
        for (int dc = -half; dc <= half; ++dc) {
          const int c = (c0 + dc + cols) % cols;  // azimuth wraps around
          const int32_t q = r * cols + c;
          if (image.winner[q] < 0 || pixel_class[q] < 0) continue;
          const float diff = std::fabs(range_channel[q] - range);
          if (diff <= options.cutoff_m) candidates.emplace_back(diff, q);
          if (diff < nearest_diff) {  // row-major scan: ties go to the first pixel
            nearest_diff = diff;
            nearest = q;
          }
        }
      }
      if (candidates.empty()) {
        // Hidden far behind its pixel's point or alone in range (a sparse
        // crown, grazing ground): the nearest surface in range is the best
        // guess, trusted less the farther it is.
        if (nearest < 0) continue;
        out.cls[i] = pixel_class[nearest];
        out.confidence[i] = std::max(pixel_confidence[nearest], 1e-3f) * options.cutoff_m / nearest_diff;
        continue;
      }
      const size_t k = std::min(candidates.size(), static_cast<size_t>(options.k));
      // Ties by pixel index: the same scan always gives the same labels.
      std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(k), candidates.end());
      std::array<float, kMaxClasses> weight{};
      std::array<int, kMaxClasses> votes{};
      float total = 0;
      for (size_t j = 0; j < k; ++j) {
        const int32_t q = candidates[j].second;
        const int c = pixel_class[q];
        if (c >= num_classes) throw Error("back-projection: pixel class out of range");
        const float w = std::max(pixel_confidence[q], 1e-3f);
        weight[c] += w;
        votes[c] += 1;
        total += w;
      }
      int best = 0;
      for (int c = 1; c < num_classes; ++c) {
        if (weight[c] > weight[best]) best = c;
      }
      out.cls[i] = static_cast<int8_t>(best);
      // The winning share of the votes times the winners' mean confidence.
      out.confidence[i] = (weight[best] / total) * (weight[best] / static_cast<float>(votes[best]));
    }
  });
  return out;
}

}  // namespace forestinv::segment
