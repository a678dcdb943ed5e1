#include "forestinv/segment/ground_filter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {

namespace {

constexpr double kMaxCells = 64e6;
constexpr uint64_t kNoSeed = std::numeric_limits<uint64_t>::max();
// A ground judgement needs this many seeds in the window; the window doubles
// up to kMaxWidenings times to find them.
constexpr size_t kMinWindowSeeds = 8;
constexpr int kMaxWidenings = 3;
// The coarse level: cells and window this many times the fine ones, a loose
// tolerance (it only has to tell the ground from things a metre or more above
// it), and fine seeds this far above its surface are not ground.
constexpr double kCoarseFactor = 4;
constexpr double kCoarseToleranceM = 0.5;
constexpr double kCoarsePriorAboveM = 1.0;

// Weighted least-squares sums of a plane z = a + b·x + c·y in coordinates
// relative to the cell the plane is for.
struct PlaneSums {
  double w = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0, z = 0, xz = 0, yz = 0;
  void Add(double px, double py, double pz, double weight) {
    w += weight;
    x += weight * px;
    y += weight * py;
    xx += weight * px * px;
    xy += weight * px * py;
    yy += weight * py * py;
    z += weight * pz;
    xz += weight * px * pz;
    yz += weight * py * pz;
  }
  // Solves for (a, b, c). A small ridge on the slopes keeps a fit through
  // collinear candidates (a one-cell-wide transect) finite and close to flat
  // across the line instead of arbitrary; it shifts a well-spread fit by far
  // less than a millimetre.
  bool Solve(double ridge, Eigen::Vector3d* abc) const {
    if (w <= 0) return false;
    Eigen::Matrix3d a;
    a << w, x, y, x, xx + ridge * w, xy, y, xy, yy + ridge * w;
    const Eigen::Vector3d b(z, xz, yz);
    *abc = a.ldlt().solve(b);
    return abc->allFinite();
  }
};

struct Box2 {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
};

Box2 Bounds(const std::vector<Eigen::Vector3d>& points) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), 8192), Box2(),
      [&](const tbb::blocked_range<size_t>& r, Box2 b) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          b.lo = b.lo.cwiseMin(points[i]);
          b.hi = b.hi.cwiseMax(points[i]);
        }
        return b;
      },
      [](Box2 a, const Box2& b) {
        a.lo = a.lo.cwiseMin(b.lo);
        a.hi = a.hi.cwiseMax(b.hi);
        return a;
      });
}

// The grid, each cell's lowest point, and whether that point is ground.
class SeedGrid {
 public:
  SeedGrid(const std::vector<Eigen::Vector3d>& points, double cell_size_m) : points_(points), cell_(cell_size_m) {
    const Box2 box = Bounds(points);
    if (!box.lo.allFinite() || !box.hi.allFinite()) throw Error("ground filter: a point is not finite");
    origin_ = box.lo.head<2>();
    z_min_ = box.lo.z();
    const double cx = std::floor((box.hi.x() - box.lo.x()) / cell_) + 1;
    const double cy = std::floor((box.hi.y() - box.lo.y()) / cell_) + 1;
    if (cx * cy > kMaxCells) {
      throw Error("ground filter: the map spans " + std::to_string(cx * cell_) + " x " + std::to_string(cy * cell_) +
                  " m, over " + std::to_string(kMaxCells) + " ground cells of " + std::to_string(cell_) + " m");
    }
    nx_ = static_cast<int>(cx);
    ny_ = static_cast<int>(cy);
    FindLowest();
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  double cell() const { return cell_; }
  size_t CellOf(const Eigen::Vector3d& p) const {
    const int x = std::min(nx_ - 1, static_cast<int>((p.x() - origin_.x()) / cell_));
    const int y = std::min(ny_ - 1, static_cast<int>((p.y() - origin_.y()) / cell_));
    return static_cast<size_t>(y) * nx_ + x;
  }
  Eigen::Vector2d CentreOf(int x, int y) const { return origin_ + Eigen::Vector2d(x + 0.5, y + 0.5) * cell_; }
  bool HasSeed(size_t c) const { return seed_[c] != kNoSeed; }
  const Eigen::Vector3d& Seed(size_t c) const { return points_[static_cast<uint32_t>(seed_[c])]; }

 private:
  // The lowest point of each cell by an atomic minimum over (z, index) packed in
  // 64 bits: a total order, so the winner does not depend on the thread count.
  void FindLowest() {
    std::vector<std::atomic<uint64_t>> lowest(static_cast<size_t>(nx_) * ny_);
    for (auto& a : lowest) a.store(kNoSeed, std::memory_order_relaxed);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, points_.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        // Non-negative floats order like their bit patterns.
        const float dz = static_cast<float>(points_[i].z() - z_min_);
        uint32_t bits;
        std::memcpy(&bits, &dz, sizeof bits);
        const uint64_t packed = (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(i);
        std::atomic<uint64_t>& slot = lowest[CellOf(points_[i])];
        uint64_t seen = slot.load(std::memory_order_relaxed);
        while (packed < seen && !slot.compare_exchange_weak(seen, packed, std::memory_order_relaxed)) {
        }
      }
    });
    seed_.resize(lowest.size());
    for (size_t c = 0; c < lowest.size(); ++c) {
      const uint64_t v = lowest[c].load(std::memory_order_relaxed);
      seed_[c] = v == kNoSeed ? kNoSeed : (v & 0xffffffffu);
    }
  }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  Eigen::Vector2d origin_;
  double z_min_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<uint64_t> seed_;  // index of the lowest point, or kNoSeed
};

// How one level of the pyramid judges its seeds.
struct Judge {
  double window_m;         // radius of the lower-envelope plane fit
  double tolerance_m;      // a seed this far above the plane is still ground
  double below_m;          // ... and this far below it
  const GroundSurface* prior = nullptr;  // the coarser level's surface, if any
  double prior_above_m = 0;              // seeds higher above the prior are never ground
};

// Seeds that may be ground at all: not far above the coarser level's surface.
std::vector<uint8_t> Candidates(const SeedGrid& grid, const Judge& judge) {
  std::vector<uint8_t> out(static_cast<size_t>(grid.nx()) * grid.ny(), 0);
  for (size_t c = 0; c < out.size(); ++c) {
    if (!grid.HasSeed(c)) continue;
    const Eigen::Vector3d& p = grid.Seed(c);
    const double prior = judge.prior ? judge.prior->HeightAt(p.x(), p.y()) : NAN;
    out[c] = !std::isfinite(prior) || p.z() - prior <= judge.prior_above_m;
  }
  return out;
}

// Is the lowest point of cell (x, y) ground? A lower-envelope plane fit through
// the candidate seeds within the window around the cell: each pass drops the
// seeds more than the pass's threshold above the last plane (and far below
// it), so raised seeds lose their pull on the plane step by step. Where the
// window holds too few seeds to judge by, it widens, and the tolerance with
// it: a plane over a wider window misses curved ground by more.
bool IsGroundSeed(const SeedGrid& grid, const std::vector<uint8_t>& candidate, int x, int y, const Judge& judge,
                  std::vector<Eigen::Vector4d>* scratch) {
  const Eigen::Vector2d centre = grid.CentreOf(x, y);
  const Eigen::Vector3d& own = grid.Seed(static_cast<size_t>(y) * grid.nx() + x);
  auto& near = *scratch;  // (dx, dy, dz, weight) relative to this cell's seed
  double window = judge.window_m;
  for (int widen = 0;; ++widen, window *= 2) {
    const int reach = static_cast<int>(std::ceil(window / grid.cell()));
    near.clear();
    for (int v = std::max(0, y - reach); v <= std::min(grid.ny() - 1, y + reach); ++v) {
      for (int u = std::max(0, x - reach); u <= std::min(grid.nx() - 1, x + reach); ++u) {
        const size_t c = static_cast<size_t>(v) * grid.nx() + u;
        if (!candidate[c]) continue;
        const double d2 = (grid.CentreOf(u, v) - centre).squaredNorm() / (window * window);
        if (d2 > 1) continue;
        const Eigen::Vector3d d = grid.Seed(c) - own;
        near.emplace_back(d.x(), d.y(), d.z(), 1.0 - 0.75 * d2);
      }
    }
    if (near.size() >= kMinWindowSeeds || widen == kMaxWidenings) break;
  }
  if (near.size() < 3) return true;  // an isolated patch: nothing to judge it against
  const double ridge = 1e-2 * grid.cell() * grid.cell();
  const double tol = judge.tolerance_m * window / judge.window_m;
  const double thresholds[] = {INFINITY, 4 * tol, 2 * tol, tol};
  Eigen::Vector3d plane(0, 0, 0);
  bool have = false;
  for (double t : thresholds) {
    PlaneSums sums;
    for (const auto& q : near) {
      const double r = have ? q.z() - (plane[0] + plane[1] * q.x() + plane[2] * q.y()) : 0;
      if (r <= t && r >= -judge.below_m) sums.Add(q.x(), q.y(), q.z(), q.w());
    }
    Eigen::Vector3d next;
    if (!sums.Solve(ridge, &next)) break;
    plane = next;
    have = true;
  }
  // The own seed sits at (0, 0, 0) in these coordinates.
  const double r = -plane[0];
  return !have || (r <= tol && r >= -judge.below_m);
}

std::vector<uint8_t> JudgeSeeds(const SeedGrid& grid, const Judge& judge) {
  const std::vector<uint8_t> candidate = Candidates(grid, judge);
  std::vector<uint8_t> ground(candidate.size(), 0);
  const int nx = grid.nx();
  tbb::parallel_for(tbb::blocked_range<int>(0, grid.ny(), 2), [&](const tbb::blocked_range<int>& r) {
    std::vector<Eigen::Vector4d> scratch;
    for (int y = r.begin(); y != r.end(); ++y) {
      for (int x = 0; x < nx; ++x) {
        const size_t c = static_cast<size_t>(y) * nx + x;
        if (candidate[c]) ground[c] = IsGroundSeed(grid, candidate, x, y, judge, &scratch) ? 1 : 0;
      }
    }
  });
  return ground;
}

// The surface at cell centres: a weighted plane through the ground seeds
// within the window, widened (up to 8 times) where there are too few. Every
// cell when `all_cells`, else those next to a cell with points.
GroundSurface FitSurface(const SeedGrid& grid, const std::vector<uint8_t>& ground, double window_m, bool all_cells) {
  const int nx = grid.nx(), ny = grid.ny();
  GroundSurface s;
  s.origin_m = grid.origin();
  s.cell_size_m = grid.cell();
  s.nx = nx;
  s.ny = ny;
  s.height_m.assign(static_cast<size_t>(nx) * ny, NAN);
  const double ridge = 1e-2 * grid.cell() * grid.cell();
  double z0 = 0;  // a reference height, for sums of small numbers
  for (size_t c = 0; c < ground.size(); ++c) {
    if (ground[c]) {
      z0 = grid.Seed(c).z();
      break;
    }
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, ny, 2), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      for (int x = 0; x < nx; ++x) {
        bool needed = all_cells;
        for (int v = std::max(0, y - 1); v <= std::min(ny - 1, y + 1) && !needed; ++v) {
          for (int u = std::max(0, x - 1); u <= std::min(nx - 1, x + 1) && !needed; ++u) {
            needed = grid.HasSeed(static_cast<size_t>(v) * nx + u);
          }
        }
        if (!needed) continue;
        const Eigen::Vector2d centre = grid.CentreOf(x, y);
        for (double window = window_m; window <= 8 * window_m; window *= 2) {
          const int reach = static_cast<int>(std::ceil(window / grid.cell()));
          PlaneSums sums;
          int n = 0;
          for (int v = std::max(0, y - reach); v <= std::min(ny - 1, y + reach); ++v) {
            for (int u = std::max(0, x - reach); u <= std::min(nx - 1, x + reach); ++u) {
              const size_t c = static_cast<size_t>(v) * nx + u;
              if (!ground[c]) continue;
              const Eigen::Vector3d& p = grid.Seed(c);
              const double d2 = (p.head<2>() - centre).squaredNorm() / (window * window);
              if (d2 > 1) continue;
              sums.Add(p.x() - centre.x(), p.y() - centre.y(), p.z() - z0, 1.0 - 0.75 * d2);
              ++n;
            }
          }
          Eigen::Vector3d plane;
          if (n >= 3 && sums.Solve(ridge, &plane)) {
            s.height_m[static_cast<size_t>(y) * nx + x] = static_cast<float>(plane[0] + z0);
            break;
          }
        }
      }
    }
  });
  return s;
}

}  // namespace

double GroundSurface::HeightAt(double x, double y) const {
  const double u = (x - origin_m.x()) / cell_size_m - 0.5;
  const double v = (y - origin_m.y()) / cell_size_m - 0.5;
  const int own_x = static_cast<int>(std::floor(u + 0.5));
  const int own_y = static_cast<int>(std::floor(v + 0.5));
  if (own_x < 0 || own_y < 0 || own_x >= nx || own_y >= ny) return NAN;
  const int x0 = static_cast<int>(std::floor(u));
  const int y0 = static_cast<int>(std::floor(v));
  if (x0 >= 0 && y0 >= 0 && x0 + 1 < nx && y0 + 1 < ny) {
    const size_t c = static_cast<size_t>(y0) * nx + x0;
    const double h00 = height_m[c], h10 = height_m[c + 1], h01 = height_m[c + nx], h11 = height_m[c + nx + 1];
    if (std::isfinite(h00) && std::isfinite(h10) && std::isfinite(h01) && std::isfinite(h11)) {
      const double fu = u - x0, fv = v - y0;
      return (1 - fv) * ((1 - fu) * h00 + fu * h10) + fv * ((1 - fu) * h01 + fu * h11);
    }
  }
  return height_m[static_cast<size_t>(own_y) * nx + own_x];
}

GroundFilterResult FilterGround(const std::vector<Eigen::Vector3d>& points, const config::SegmentOptions& options) {
  GroundFilterResult result;
  if (points.empty()) return result;
  // A coarse level first, so that a patch where the ground is hidden (around
  // the sensor's path, where only stems higher up are seen; a thicket) is judged
  // against the ground beyond it: its seeds, far above the coarse surface, are
  // no candidates at the fine level.
  const SeedGrid coarse(points, kCoarseFactor * options.ground_cell_size_m);
  const Judge coarse_judge{kCoarseFactor * options.ground_window_m, kCoarseToleranceM,
                           options.ground_below_tolerance_m};
  const GroundSurface coarse_surface =
      FitSurface(coarse, JudgeSeeds(coarse, coarse_judge), kCoarseFactor * options.ground_window_m, true);

  const SeedGrid grid(points, options.ground_cell_size_m);
  const Judge judge{options.ground_window_m, options.ground_seed_tolerance_m, options.ground_below_tolerance_m,
                    &coarse_surface, kCoarsePriorAboveM};
  const std::vector<uint8_t> ground = JudgeSeeds(grid, judge);
  for (size_t c = 0; c < ground.size(); ++c) {
    result.seed_cells += grid.HasSeed(c) ? 1 : 0;
    result.ground_cells += ground[c];
  }
  result.surface = FitSurface(grid, ground, options.ground_window_m, false);
  const GroundSurface& s = result.surface;
  result.height_above_ground_m.resize(points.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      result.height_above_ground_m[i] = static_cast<float>(points[i].z() - s.HeightAt(points[i].x(), points[i].y()));
    }
  });
  return result;
}

}  // namespace forestinv::segment
