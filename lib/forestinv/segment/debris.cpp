#include "forestinv/segment/debris.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/dem/ground_plane.hpp"
#include "forestinv/segment/ground_filter.hpp"

namespace forestinv::segment {

namespace {

constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);
constexpr uint8_t kFoliage = static_cast<uint8_t>(SemanticClass::kFoliage);
constexpr uint8_t kOther = static_cast<uint8_t>(SemanticClass::kOther);

// The fine surface: points this close to the provisional ground feed it, in
// cells of kCellM (coarser only when the plot would need more than kMaxCells),
// a plane through the cell medians within kWindowM of each cell, refitted
// without the cells more than kTrimM above it (dem::FitTrimmedPlane).
constexpr double kSurfaceBandM = 0.06;
constexpr double kCellM = 0.25;
constexpr double kMaxCells = 64e6;
constexpr double kWindowM = 1.0;
constexpr double kTrimM = 0.03;
constexpr size_t kMinPlaneCells = 4;
// Columns of the raised test, the fewest candidates a raised column holds,
// and how far above the fine surface a point of a debris column has to be to
// become other (the foot of a rock or log that shares a column with the
// ground it stands on). On rough ground — real litter and micro-relief, the
// TreeLS pine plot: 2.8 cm against 1.5 cm on the simulator's — a column is
// raised only above kRaisedRoughness × the roughness, and points of debris
// columns are other above one roughness.
constexpr double kColumnM = 0.1;
constexpr size_t kMinColumnPoints = 2;
constexpr double kKeepAboveM = 0.015;
constexpr double kRaisedRoughness = 2;

int64_t ColumnKey(int64_t ix, int64_t iy) {
  return static_cast<int64_t>(static_cast<uint64_t>(ix) << 32) | static_cast<int64_t>(static_cast<uint32_t>(iy));
}
int64_t ColumnX(int64_t key) { return key >> 32; }
int64_t ColumnY(int64_t key) { return static_cast<int32_t>(static_cast<uint32_t>(key & 0xffffffff)); }

// Median heights of the surface-band points per cell, then the trimmed local planes.
GroundSurface FineSurface(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& feed) {
  GroundSurface s;
  if (feed.empty()) return s;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (uint32_t i : feed) {
    lo = lo.cwiseMin(points[i].head<2>());
    hi = hi.cwiseMax(points[i].head<2>());
  }
  const Eigen::Vector2d span = hi - lo;
  s.cell_size_m = std::max(kCellM, std::sqrt((span.x() + 1) * (span.y() + 1) / kMaxCells));
  s.origin_m = lo;
  s.nx = static_cast<int>(span.x() / s.cell_size_m) + 1;
  s.ny = static_cast<int>(span.y() / s.cell_size_m) + 1;
  const size_t cells = static_cast<size_t>(s.nx) * static_cast<size_t>(s.ny);
  struct Sample {
    uint32_t cell;
    float z;
    uint32_t point;
    bool operator<(const Sample& o) const { return cell != o.cell ? cell < o.cell : z < o.z; }
  };
  std::vector<Sample> by_cell(feed.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, feed.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const Eigen::Vector3d& p = points[feed[k]];
      const int cx = std::min(s.nx - 1, static_cast<int>((p.x() - lo.x()) / s.cell_size_m));
      const int cy = std::min(s.ny - 1, static_cast<int>((p.y() - lo.y()) / s.cell_size_m));
      by_cell[k] = {static_cast<uint32_t>(cy) * static_cast<uint32_t>(s.nx) + static_cast<uint32_t>(cx),
                    static_cast<float>(p.z()), feed[k]};
    }
  });
  tbb::parallel_sort(by_cell.begin(), by_cell.end());
  // Each cell's median height, placed at the mean position of its points (a
  // cell at the edge of the map, half full, on a slope: its median is not the
  // height at its centre).
  std::vector<float> median(cells, NAN);
  std::vector<Eigen::Vector2f> offset(cells, Eigen::Vector2f::Zero());
  for (size_t a = 0; a < by_cell.size();) {
    size_t b = a;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    while (b < by_cell.size() && by_cell[b].cell == by_cell[a].cell) sum += points[by_cell[b++].point].head<2>();
    const uint32_t c = by_cell[a].cell;
    median[c] = by_cell[a + (b - a) / 2].z;
    const Eigen::Vector2d centre = lo + s.cell_size_m * Eigen::Vector2d(c % s.nx + 0.5, c / s.nx + 0.5);
    offset[c] = (sum / static_cast<double>(b - a) - centre).cast<float>();
    a = b;
  }
  s.height_m.assign(cells, NAN);
  const int reach = static_cast<int>(std::ceil(kWindowM / s.cell_size_m));
  const double reach_sq = (kWindowM / s.cell_size_m) * (kWindowM / s.cell_size_m);
  tbb::parallel_for(tbb::blocked_range<int>(0, s.ny, 16), [&](const tbb::blocked_range<int>& rows) {
    std::vector<Eigen::Vector3d> window;
    for (int y = rows.begin(); y != rows.end(); ++y) {
      for (int x = 0; x < s.nx; ++x) {
        const size_t c = static_cast<size_t>(y) * s.nx + x;
        window.clear();
        for (int dy = -reach; dy <= reach; ++dy) {
          const int yy = y + dy;
          if (yy < 0 || yy >= s.ny) continue;
          for (int dx = -reach; dx <= reach; ++dx) {
            const int xx = x + dx;
            if (xx < 0 || xx >= s.nx || dx * dx + dy * dy > reach_sq) continue;
            const size_t n = static_cast<size_t>(yy) * s.nx + xx;
            if (std::isnan(median[n])) continue;
            window.emplace_back(dx * s.cell_size_m + offset[n].x(), dy * s.cell_size_m + offset[n].y(), median[n]);
          }
        }
        // A cell without a median (under a rock or a log, whose tops are not
        // near the provisional ground) takes the plane of the cells around it.
        const dem::PlaneFit fit = window.size() >= kMinPlaneCells
                                      ? dem::FitTrimmedPlane(window, kTrimM, std::numeric_limits<double>::infinity())
                                      : dem::PlaneFit();
        const double height = fit.ok && fit.inliers >= kMinPlaneCells ? fit.height_m : median[c];
        if (std::isnan(height)) continue;
        s.height_m[c] = static_cast<float>(height);
      }
    }
  });
  return s;
}

}  // namespace

DebrisOptions DebrisOptionsOf(const config::SegmentOptions& options) {
  DebrisOptions o;
  o.min_height_m = options.debris_min_height_m;
  o.min_area_m2 = options.debris_min_area_m2;
  o.max_height_m = options.other_max_height_m;
  return o;
}

DebrisStats MarkDebris(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_above_ground_m,
                       const DebrisOptions& options, std::vector<uint8_t>* labels) {
  const auto start = std::chrono::steady_clock::now();
  if (labels->size() != points.size() || height_above_ground_m.size() != points.size()) {
    throw Error("segment: debris: the points, their heights and their labels differ in number");
  }
  if (!(options.min_height_m > 0) || !(options.min_area_m2 >= 0) || !(options.max_height_m > options.min_height_m)) {
    throw Error("segment: debris: need min_height_m > 0, min_area_m2 >= 0 and max_height_m > min_height_m");
  }
  DebrisStats stats;
  std::vector<uint32_t> candidates, feed;
  for (size_t i = 0; i < points.size(); ++i) {
    const uint8_t l = (*labels)[i];
    const float h = height_above_ground_m[i];
    if ((l != kGround && l != kOther) || !std::isfinite(h) || h > options.max_height_m) continue;
    candidates.push_back(static_cast<uint32_t>(i));
    if (std::abs(h) < kSurfaceBandM && l == kGround) feed.push_back(static_cast<uint32_t>(i));
  }
  const GroundSurface fine = FineSurface(points, feed);

  // Height over the fine surface and column of every candidate, sorted by column.
  struct Entry {
    int64_t column;
    float rise_m;  // over the fine surface
    uint32_t point;
  };
  std::vector<Entry> entries(candidates.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const Eigen::Vector3d& p = points[candidates[k]];
      const double ground = fine.HeightAt(p.x(), p.y());
      entries[k] = {ColumnKey(static_cast<int64_t>(std::floor(p.x() / kColumnM)),
                              static_cast<int64_t>(std::floor(p.y() / kColumnM))),
                    // Far from any point near the ground, the provisional ground's height.
                    static_cast<float>(std::isfinite(ground) ? p.z() - ground : height_above_ground_m[candidates[k]]),
                    candidates[k]};
    }
  });
  stats.candidates = entries.size();
  tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.column != b.column ? a.column < b.column : a.rise_m < b.rise_m;
  });
  // How rough the ground is: the spread of the candidates' rises below their
  // median (debris only adds to the top).
  double roughness_m = 0;
  if (!entries.empty()) {
    std::vector<float> rises(entries.size());
    for (size_t k = 0; k < entries.size(); ++k) rises[k] = entries[k].rise_m;
    const size_t mid = rises.size() / 2, low = rises.size() * 16 / 100;
    std::nth_element(rises.begin(), rises.begin() + mid, rises.end());
    const float median = rises[mid];
    std::nth_element(rises.begin(), rises.begin() + low, rises.begin() + mid);
    roughness_m = median - rises[low];
  }
  const double raised_above_m = std::max(options.min_height_m, kRaisedRoughness * roughness_m);
  const double keep_above_m = std::max(kKeepAboveM, roughness_m);
  stats.roughness_m = roughness_m;
  std::vector<int64_t> columns;      // sorted, unique
  std::vector<size_t> column_begin;  // into entries
  for (size_t k = 0; k < entries.size(); ++k) {
    if (k == 0 || entries[k].column != entries[k - 1].column) {
      columns.push_back(entries[k].column);
      column_begin.push_back(k);
    }
  }
  column_begin.push_back(entries.size());
  const auto find_column = [&](int64_t key) -> int64_t {
    const auto it = std::lower_bound(columns.begin(), columns.end(), key);
    return it != columns.end() && *it == key ? it - columns.begin() : -1;
  };
  // 1: the column's lowest candidate is raised; 2: and it is not alone there.
  // A lone point is weak evidence: it links a piece but does not add to its area.
  std::vector<char> raised(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    if (entries[column_begin[c]].rise_m <= raised_above_m) continue;
    raised[c] = column_begin[c + 1] - column_begin[c] >= kMinColumnPoints ? 2 : 1;
    stats.raised_columns += raised[c] == 2;
  }

  // Pieces of touching raised columns; kept pieces and the ring around them are debris.
  const size_t min_columns = static_cast<size_t>(std::ceil(options.min_area_m2 / (kColumnM * kColumnM) - 1e-9));
  std::vector<char> seen(columns.size()), debris(columns.size());
  std::vector<size_t> piece, stack;
  for (size_t c0 = 0; c0 < columns.size(); ++c0) {
    if (!raised[c0] || seen[c0]) continue;
    size_t strong = 0;
    piece.clear();
    stack.assign(1, c0);
    seen[c0] = 1;
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      piece.push_back(c);
      strong += raised[c] == 2;
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const int64_t n = find_column(ColumnKey(ColumnX(columns[c]) + dx, ColumnY(columns[c]) + dy));
          if (n >= 0 && raised[n] && !seen[n]) {
            seen[n] = 1;
            stack.push_back(static_cast<size_t>(n));
          }
        }
      }
    }
    ++stats.pieces;
    if (strong < std::max<size_t>(1, min_columns)) continue;
    ++stats.pieces_kept;
    for (size_t c : piece) {
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const int64_t n = find_column(ColumnKey(ColumnX(columns[c]) + dx, ColumnY(columns[c]) + dy));
          if (n >= 0) debris[n] = 1;
        }
      }
    }
  }
  for (size_t c = 0; c < columns.size(); ++c) {
    for (size_t k = column_begin[c]; k < column_begin[c + 1]; ++k) {
      uint8_t& l = (*labels)[entries[k].point];
      if (debris[c]) {
        if (entries[k].rise_m > keep_above_m && l != kOther) {
          l = kOther;
          ++stats.points_relabelled;
        }
      } else if (l == kOther) {
        const bool low = entries[k].rise_m <= raised_above_m;
        if (low && options.low_other_elsewhere_is_ground) {
          l = kGround;
          ++stats.other_dropped;
        } else if (!low && options.other_elsewhere_is_foliage) {
          l = kFoliage;
          ++stats.other_dropped;
        }
      }
    }
  }
  stats.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace forestinv::segment
