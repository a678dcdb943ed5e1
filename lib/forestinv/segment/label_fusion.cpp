#include "forestinv/segment/label_fusion.hpp"

#include <tbb/parallel_for.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

// 21 bits per axis: ±1 048 576 voxels, ±84 km at 8 cm — any plot, in UTM too
// once the map is local (odometry maps are).
constexpr int64_t kBits = 21;
constexpr int64_t kOffset = int64_t{1} << (kBits - 1);
constexpr int64_t kMask = (int64_t{1} << kBits) - 1;

int Argmax(const std::array<float, kNumSemanticClasses>& v) {
  int best = -1;
  float w = 0;
  for (int c = 1; c < kNumSemanticClasses; ++c) {
    if (v[c] > w) {
      w = v[c];
      best = c;
    }
  }
  return best;
}

}  // namespace

LabelFusion::LabelFusion(const LabelFusionOptions& options) : options_(options) {
  if (!(options.voxel_m > 0) || !(options.range_scale_m > 0)) {
    throw Error("label fusion: voxel size and range scale must be > 0");
  }
}

int64_t LabelFusion::Pack(int64_t x, int64_t y, int64_t z) {
  return (((x + kOffset) & kMask) << (2 * kBits)) | (((y + kOffset) & kMask) << kBits) | ((z + kOffset) & kMask);
}

int64_t LabelFusion::Key(const Eigen::Vector3d& p) const {
  const double inv = 1.0 / options_.voxel_m;
  return Pack(static_cast<int64_t>(std::floor(p.x() * inv)), static_cast<int64_t>(std::floor(p.y() * inv)),
              static_cast<int64_t>(std::floor(p.z() * inv)));
}

void LabelFusion::AddScan(const std::vector<Eigen::Vector3d>& points, const std::vector<uint8_t>& label,
                          const std::vector<float>& confidence, const std::vector<float>& range_m) {
  if (label.size() != points.size() || confidence.size() != points.size() || range_m.size() != points.size()) {
    throw Error("label fusion: labels, confidences and ranges must match the points");
  }
  const double inv_scale = 1.0 / options_.range_scale_m;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || label[i] >= kNumSemanticClasses || label[i] == 0) continue;
    const double r = range_m[i] * inv_scale;
    const float w = static_cast<float>(std::max(confidence[i], 1e-3f) / (1.0 + r * r));
    votes_[Key(points[i])][label[i]] += w;
  }
}

std::vector<uint8_t> LabelFusion::Labels(const std::vector<Eigen::Vector3d>& points, size_t* unvoted) const {
  std::vector<uint8_t> out(points.size(), static_cast<uint8_t>(SemanticClass::kOther));
  std::vector<uint8_t> missing(points.size(), 0);
  const double inv = 1.0 / options_.voxel_m;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3d& p = points[i];
      if (!p.allFinite()) {
        missing[i] = 1;
        continue;
      }
      const int64_t x = static_cast<int64_t>(std::floor(p.x() * inv));
      const int64_t y = static_cast<int64_t>(std::floor(p.y() * inv));
      const int64_t z = static_cast<int64_t>(std::floor(p.z() * inv));
      int best = -1;
      if (auto it = votes_.find(Pack(x, y, z)); it != votes_.end()) best = Argmax(it->second);
      if (best < 0) {
        Votes around{};
        for (int64_t dx = -1; dx <= 1; ++dx) {
          for (int64_t dy = -1; dy <= 1; ++dy) {
            for (int64_t dz = -1; dz <= 1; ++dz) {
              auto it = votes_.find(Pack(x + dx, y + dy, z + dz));
              if (it == votes_.end()) continue;
              for (int c = 0; c < kNumSemanticClasses; ++c) around[c] += it->second[c];
            }
          }
        }
        best = Argmax(around);
      }
      if (best < 0) {
        missing[i] = 1;
      } else {
        out[i] = static_cast<uint8_t>(best);
      }
    }
  });
  size_t n = 0;
  for (uint8_t m : missing) n += m;
  if (unvoted) *unvoted = n;
  return out;
}

}  // namespace forestinv::segment
