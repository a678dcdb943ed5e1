#include "forestinv/sim/keep_out.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

constexpr size_t kChunkSegments = 32;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len_sq = ab.squaredNorm();
  const double t = len_sq > 0 ? std::clamp((p - a).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

bool SegmentsCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

// Distance between segments a–b and c–d: zero when they cross, otherwise the
// closest endpoint-to-segment distance.
double SegmentSegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                              const Eigen::Vector2d& d) {
  if (SegmentsCross(a, b, c, d)) return 0.0;
  return std::min({PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d),
                   PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)});
}

// Distance from the box lo–hi to the segment's bounding box (a cheap lower
// bound on the distance to anything inside the box).
double BoxGap(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const Eigen::Vector2d& a,
              const Eigen::Vector2d& b) {
  const Eigen::Vector2d qlo = a.cwiseMin(b), qhi = a.cwiseMax(b);
  const double gx = std::max({0.0, lo.x() - qhi.x(), qlo.x() - hi.x()});
  const double gy = std::max({0.0, lo.y() - qhi.y(), qlo.y() - hi.y()});
  return std::hypot(gx, gy);
}

}  // namespace

KeepOutCorridor::KeepOutCorridor(std::vector<Eigen::Vector2d> path_xy_m, double radius_m)
    : path_(std::move(path_xy_m)), radius_m_(radius_m) {
  if (!(radius_m >= 0) || !std::isfinite(radius_m)) {
    throw Error("keep_out_radius_m: must be >= 0 and finite (got " + std::to_string(radius_m) + ")");
  }
  for (const Eigen::Vector2d& p : path_) {
    if (!p.allFinite()) throw Error("keep_out_path_xy_m: path points must be finite");
  }
  for (size_t first = 0; first < path_.size(); first += kChunkSegments) {
    const size_t last = std::min(first + kChunkSegments, path_.size() - 1);
    Chunk c{first, last, path_[first], path_[first]};
    for (size_t i = first; i <= last; ++i) {
      c.lo = c.lo.cwiseMin(path_[i]);
      c.hi = c.hi.cwiseMax(path_[i]);
    }
    chunks_.push_back(c);
    if (last == path_.size() - 1) break;
  }
}

double KeepOutCorridor::Distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double give_up_m) const {
  double best = kInfinity;
  for (const Chunk& c : chunks_) {
    if (BoxGap(c.lo, c.hi, a, b) >= std::min(best, give_up_m)) continue;
    if (c.first == c.last) best = std::min(best, PointSegmentDistance(path_[c.first], a, b));
    for (size_t i = c.first; i < c.last; ++i) {
      best = std::min(best, SegmentSegmentDistance(a, b, path_[i], path_[i + 1]));
    }
  }
  return best;
}

double KeepOutCorridor::DistanceToPath(const Eigen::Vector2d& p) const { return Distance(p, p, kInfinity); }

double KeepOutCorridor::DistanceToPath(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
  return Distance(a, b, kInfinity);
}

bool KeepOutCorridor::Blocks(const Eigen::Vector2d& p, double object_radius_m) const {
  return BlocksSegment(p, p, object_radius_m);
}

bool KeepOutCorridor::BlocksSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                    double object_radius_m) const {
  if (path_.empty()) return false;
  const double reach = radius_m_ + object_radius_m;
  return Distance(a, b, reach) < reach;
}

}  // namespace forestinv::sim
