#include "forestinv/dem/ground_outliers.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>

#include "forestinv/dem/ground_plane.hpp"
#include "forestinv/dem/point_grid.hpp"

namespace forestinv::dem {

namespace {

// The envelope is estimated from at most this many neighbours (an even
// subsample by position in grid order): plenty for one location parameter, and
// the cost per point stays bounded on dense clouds.
constexpr size_t kMaxNeighbours = 64;
// Iterations of the trimmed mean; it usually settles after two.
constexpr int kMaxIterations = 5;
// A point with too few neighbours is judged on a neighbourhood up to this many
// times wider, so that lone returns in sparse areas are checked too.
constexpr double kMaxRadiusGrowth = 4.0;
// Rejection passes: each re-judges, against the survivors, the points whose
// neighbourhood lost a point in the pass before, if they stood more than
// kNearThreshold of the way to a threshold or lost more than kLostShare of
// their neighbours. A few raised points removed barely move a trimmed mean, so
// points well inside the band keep their verdict; skipping them makes a pass
// cost a fraction of the first, while the core of a raised cluster, whose
// level the cluster itself set, is re-judged once its rim has gone.
constexpr double kNearThreshold = 0.5;
constexpr double kLostShare = 0.1;
constexpr int kMaxPasses = 3;

enum Verdict : uint8_t { kKeep, kUnjudged, kAbove, kBelow };

// The ground level at the judged point from its neighbours' heights after
// removing the regional slope: a mean trimmed to [m − max_below, m + max_above]
// around itself, started from the lower quartile. The low start is what makes
// it an envelope: with a shrub covering most of the window the quartile still
// falls on ground, and the window then keeps the shrub out.
double TrimmedLevel(std::vector<double>* heights, const config::DemOptions& o) {
  const auto quartile = heights->begin() + static_cast<std::ptrdiff_t>(heights->size() / 4);
  std::nth_element(heights->begin(), quartile, heights->end());
  double level = *quartile;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    double sum = 0;
    size_t count = 0;
    for (double h : *heights) {
      if (h - level <= o.max_above_neighbours_m && level - h <= o.max_below_neighbours_m) sum += h, ++count;
    }
    const double next = sum / static_cast<double>(count);  // the start itself is always inside
    if (next == level) break;
    level = next;
  }
  return level;
}

struct Scratch {
  std::vector<size_t> found;
  std::vector<double> heights;
};

// One point's verdict against the points of `grid`, and how it was reached.
struct Judgement {
  double radius_m = 0;  // of the neighbourhood used
  double height_m = 0;  // above the level found there
  size_t neighbours = 0;
};

Verdict Judge(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& alive, const PointGrid& grid,
              const GroundSlopeGrid& slope, const config::DemOptions& options, Scratch* s, Judgement* out) {
  double* radius_m = &out->radius_m;
  double* height_m = &out->height_m;
  *height_m = 0;
  *radius_m = options.neighbour_radius_m;
  const auto gather = [&](double radius) {
    s->found.clear();
    grid.ForEachWithin(p.x(), p.y(), radius, [&](size_t j) {
      if (alive[j] != p) s->found.push_back(j);
    });
  };
  gather(*radius_m);
  while (s->found.size() < static_cast<size_t>(options.min_neighbours) &&
         *radius_m < kMaxRadiusGrowth * options.neighbour_radius_m) {
    *radius_m *= 2;
    gather(*radius_m);
  }
  out->neighbours = s->found.size();
  if (s->found.size() < static_cast<size_t>(options.min_neighbours)) return kUnjudged;
  const Eigen::Vector2d g = slope.At(p.x(), p.y());
  s->heights.clear();
  const size_t stride = (s->found.size() + kMaxNeighbours - 1) / kMaxNeighbours;
  for (size_t k = 0; k < s->found.size(); k += stride) {
    const Eigen::Vector3d d = alive[s->found[k]] - p;
    s->heights.push_back(d.z() - g.dot(d.head<2>()));
  }
  // Heights are relative to p, so the level's negation is p's height above it.
  *height_m = -TrimmedLevel(&s->heights, options);
  if (*height_m > options.max_above_neighbours_m) return kAbove;
  if (*height_m < -options.max_below_neighbours_m) return kBelow;
  return kKeep;
}

}  // namespace

GroundOutlierResult RejectGroundOutliers(const std::vector<Eigen::Vector3d>& points,
                                         const config::DemOptions& options) {
  GroundOutlierResult result;
  const size_t n = points.size();
  if (n == 0) return result;
  // Slope blocks a third of the slope window wide: neighbouring blocks share
  // most of their window, so the slope changes smoothly from block to block.
  const GroundSlopeGrid slope(points, options.slope_radius_m / 3, options.slope_radius_m,
                              options.max_above_neighbours_m, options.max_below_neighbours_m);
  std::vector<uint8_t> verdict(n, kKeep);
  std::vector<Judgement> judged(n);
  std::vector<uint32_t> lost(n, 0);  // neighbours rejected in the last pass
  std::vector<uint8_t> judge(n, 1);  // (re-)judge in this pass
  // Points standing out together (a shrub, a row of mixed echoes along a
  // shadow's edge) can hold each other's level up: once the worst are gone,
  // the rest stand out too, hence the passes.
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    std::vector<uint32_t> alive_index;
    std::vector<Eigen::Vector3d> alive;
    alive_index.reserve(n);
    alive.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      if (verdict[i] == kKeep || verdict[i] == kUnjudged) {
        alive_index.push_back(static_cast<uint32_t>(i));
        alive.push_back(points[i]);
      }
    }
    if (alive.empty()) break;
    // Buckets half the radius wide: a query then scans 25 small cells, about
    // 1.6× the disc's area instead of 2.9× with radius-wide ones.
    const PointGrid grid(alive, options.neighbour_radius_m / 2);
    std::vector<uint8_t> next(alive.size(), kKeep);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, alive.size()), [&](const tbb::blocked_range<size_t>& range) {
      Scratch scratch;
      for (size_t k = range.begin(); k != range.end(); ++k) {
        const size_t i = alive_index[k];
        next[k] = judge[i] ? Judge(points[i], alive, grid, slope, options, &scratch, &judged[i])
                           : static_cast<Verdict>(verdict[i]);
      }
    });
    // Apply the pass's rejections at once (each point was judged against the
    // same set), then mark for the next pass the survivors that had a rejected
    // point in their neighbourhood.
    std::vector<size_t> rejected;
    for (size_t k = 0; k < alive.size(); ++k) {
      const size_t i = alive_index[k];
      verdict[i] = next[k];
      judge[i] = 0;
      if (next[k] == kAbove || next[k] == kBelow) rejected.push_back(k);
    }
    if (rejected.empty()) break;
    for (size_t k : rejected) {
      const Eigen::Vector3d& q = alive[k];
      grid.ForEachWithin(q.x(), q.y(), kMaxRadiusGrowth * options.neighbour_radius_m, [&](size_t j) {
        const size_t i = alive_index[j];
        const double dx = points[i].x() - q.x(), dy = points[i].y() - q.y();
        if (dx * dx + dy * dy <= judged[i].radius_m * judged[i].radius_m) ++lost[i];
      });
    }
    for (size_t k = 0; k < alive.size(); ++k) {
      const size_t i = alive_index[k];
      if (lost[i] == 0 || verdict[i] == kAbove || verdict[i] == kBelow) continue;
      const Judgement& j = judged[i];
      judge[i] = j.height_m > kNearThreshold * options.max_above_neighbours_m ||
                 j.height_m < -kNearThreshold * options.max_below_neighbours_m ||
                 lost[i] > kLostShare * static_cast<double>(j.neighbours);
      lost[i] = 0;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    switch (verdict[i]) {
      case kAbove: ++result.rejected_above; break;
      case kBelow: ++result.rejected_below; break;
      case kUnjudged: ++result.unjudged; result.kept.push_back(points[i]); break;
      default: result.kept.push_back(points[i]); break;
    }
  }
  return result;
}

}  // namespace forestinv::dem
