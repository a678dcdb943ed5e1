#pragma once
// Labels for every point of a scan from the labels of its range image's
// pixels (RangeNet++'s kNN post-processing, Milioto et al. 2019): a pixel
// shows only the nearest of the points that fall into it, and a label bleeds
// across an object's silhouette in the image (a trunk's edge gets the
// background's label). So each point votes among the k pixels of a window
// around its own whose ranges are nearest its own range, within a cutoff:
// the points hidden behind a trunk's pixel take the background's label, and
// the trunk's own points keep the trunk's. A point no pixel of the window is
// within the cutoff of takes the class of the pixel nearest in range, its
// confidence scaled by cutoff / range difference.
#include <cstdint>
#include <vector>

#include "forestinv/segment/range_image.hpp"

namespace forestinv::segment {

struct BackProjectOptions {
  int window = 5;        // odd side of the search window (pixels)
  int k = 5;             // pixels voting
  float cutoff_m = 1.0f; // pixels whose range differs by more do not vote (m)
};

struct PointClasses {
  std::vector<int8_t> cls;        // per point: class index, −1 when no pixel of its window is labelled
  std::vector<float> confidence;  // per point: the winning share of the vote weight times its mean confidence (0..1)
};

// pixel_class / pixel_confidence: one per pixel (class index, −1 for empty);
// num_classes bounds the class indices. Deterministic, parallel over points.
PointClasses BackProject(const RangeImage& image, const std::vector<int8_t>& pixel_class,
                         const std::vector<float>& pixel_confidence, int num_classes,
                         const BackProjectOptions& options);

}  // namespace forestinv::segment
