#include "forestinv/trees/stem_merge.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "forestinv/trees/algebraic_circle.hpp"

namespace forestinv::trees {

namespace {

constexpr double kPi = 3.14159265358979323846;

uint32_t Root(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

bool SameStem(const AxisLine& a, const AxisLine& b, const config::ClusterOptions& o) {
  const double gap = std::max(b.min_z_m - a.max_z_m, a.min_z_m - b.max_z_m);
  if (gap > o.merge_max_gap_m || gap < -o.merge_max_overlap_m) return false;
  if (a.line_like && b.line_like) {
    const double cos_angle = std::min(1.0, std::abs(a.direction.dot(b.direction)));
    if (std::acos(cos_angle) * 180.0 / kPi > o.merge_max_angle_deg) return false;
  }
  // A piece that is not line-like has only an assumed (vertical) axis: it is not
  // held against the other piece, which may lean; two such pieces are compared
  // on their assumed axes.
  const bool test_a = a.line_like || !b.line_like;
  const bool test_b = b.line_like || !a.line_like;
  return (!test_a || a.DistanceTo(b.centroid_m) <= o.merge_max_offset_m) &&
         (!test_b || b.DistanceTo(a.centroid_m) <= o.merge_max_offset_m);
}

std::vector<uint32_t> MergeStemPieces(const std::vector<AxisLine>& pieces, const config::ClusterOptions& o) {
  const size_t n = pieces.size();
  // Pair tests in parallel, each piece listing its partners; unions afterwards in
  // index order. Components do not depend on that order anyway.
  std::vector<std::vector<uint32_t>> partners(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    for (size_t j = i + 1; j < n; ++j) {
      if (SameStem(pieces[i], pieces[j], o)) partners[i].push_back(static_cast<uint32_t>(j));
    }
  });
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t j : partners[i]) {
      uint32_t ri = Root(parent, static_cast<uint32_t>(i)), rj = Root(parent, j);
      if (ri == rj) continue;
      if (ri > rj) std::swap(ri, rj);
      parent[rj] = ri;  // the smaller index stays root
    }
  }
  std::vector<uint32_t> stem(n);
  std::vector<uint32_t> stem_of_root(n, UINT32_MAX);
  uint32_t next = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t r = Root(parent, static_cast<uint32_t>(i));
    if (stem_of_root[r] == UINT32_MAX) stem_of_root[r] = next++;
    stem[i] = stem_of_root[r];
  }
  return stem;
}

bool ArcsOfOneStem(const std::vector<Eigen::Vector3d>& xyz, const std::vector<double>& height_m,
                   const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                   const config::ClusterOptions& o) {
  constexpr double kMinOverlapM = 0.2, kMaxRangeM = 0.5;
  constexpr size_t kMinPoints = 10;
  if (a.empty() || b.empty()) return false;
  const auto extent = [&](const std::vector<uint32_t>& s) {
    const auto [lo, hi] = std::minmax_element(s.begin(), s.end(),
                                              [&](uint32_t i, uint32_t j) { return height_m[i] < height_m[j]; });
    return std::make_pair(height_m[*lo], height_m[*hi]);
  };
  const auto [a_lo, a_hi] = extent(a);
  const auto [b_lo, b_hi] = extent(b);
  double lo = std::max(a_lo, b_lo), hi = std::min(a_hi, b_hi);
  if (hi - lo < kMinOverlapM) return false;
  if (hi - lo > kMaxRangeM) {
    const double mid = (lo + hi) / 2;
    lo = mid - kMaxRangeM / 2;
    hi = mid + kMaxRangeM / 2;
  }
  std::vector<Eigen::Vector2d> union_xy;
  size_t in_a = 0, in_b = 0;
  for (const auto* s : {&a, &b}) {
    for (uint32_t i : *s) {
      if (height_m[i] < lo || height_m[i] > hi) continue;
      union_xy.push_back(xyz[i].head<2>());
      ++(s == &a ? in_a : in_b);
    }
  }
  if (in_a < kMinPoints || in_b < kMinPoints) return false;
  const CircleFit c = FitCircleTaubin(union_xy);
  return c.converged && c.rmse_m <= o.split_min_rms_m && c.radius_m >= o.split_min_radius_m &&
         c.radius_m <= o.split_max_radius_m;
}

}  // namespace forestinv::trees
