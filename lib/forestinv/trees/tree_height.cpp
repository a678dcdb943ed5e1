#include "forestinv/trees/tree_height.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {

namespace {

// Crown points are looked up in height bands this tall: within one band a
// leaning axis moves by at most its slope times half the band, which the
// search radius allows for.
constexpr double kBandM = 2.0;
// Heights beyond this many bands are clamped into the last one (a 400 m tree
// or a stray point far above the canopy).
constexpr int kMaxBands = 200;

// Shifted as unsigned: a negative cell index shifted left is undefined
// behaviour in C++17 (UBSan flagged it on plots left or below the origin).
int64_t CellKey(int64_t cx, int64_t cy) {
  return static_cast<int64_t>((static_cast<uint64_t>(cx) << 32) ^ (static_cast<uint64_t>(cy) & 0xffffffffULL));
}

// Stems' axis positions at the centre of one height band, hashed into square
// cells of the search radius: a point's candidates lie in its cell and the eight around it.
class BandGrid {
 public:
  // `stems`: (stem index, axis position) of the stems that have an axis.
  BandGrid(const std::vector<std::pair<int, Eigen::Vector2d>>& stems, double cell_m) : cell_m_(cell_m) {
    entries_.reserve(stems.size());
    for (const auto& [index, xy] : stems) entries_.emplace_back(Key(xy), index);
    std::sort(entries_.begin(), entries_.end());
  }
  template <class F>
  void ForNear(const Eigen::Vector2d& p, F&& f) const {
    const int64_t cx = static_cast<int64_t>(std::floor(p.x() / cell_m_));
    const int64_t cy = static_cast<int64_t>(std::floor(p.y() / cell_m_));
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const int64_t key = CellKey(cx + dx, cy + dy);
        auto it = std::lower_bound(entries_.begin(), entries_.end(), std::make_pair(key, -1));
        for (; it != entries_.end() && it->first == key; ++it) f(it->second);
      }
    }
  }

 private:
  int64_t Key(const Eigen::Vector2d& p) const {
    return CellKey(static_cast<int64_t>(std::floor(p.x() / cell_m_)),
                   static_cast<int64_t>(std::floor(p.y() / cell_m_)));
  }
  double cell_m_;
  std::vector<std::pair<int64_t, int>> entries_;
};

// Horizontal offset of the axis per metre of height (an axis that does not
// point upwards is taken as vertical).
Eigen::Vector2d Slope(const StemAxisPosition& a) {
  return a.direction.z() > 1e-6 ? Eigen::Vector2d(a.direction.head<2>() / a.direction.z())
                                : Eigen::Vector2d::Zero();
}

const PointField& HeightField(const PointCloud& map) {
  const PointField* h = map.FindField("height_m");
  if (h == nullptr)
    throw Error("fit-dbh: the map has no height_m field (heights above the DEM come from normalize-dem)");
  return *h;
}

}  // namespace

double Percentile(std::vector<double>* values, double p) {
  if (values->empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values->begin(), values->end());
  const double rank = p / 100.0 * static_cast<double>(values->size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, values->size() - 1);
  const double t = rank - static_cast<double>(lo);
  return (*values)[lo] + t * ((*values)[hi] - (*values)[lo]);
}

std::vector<StemAxisPosition> StemAxisPositions(const PointCloud& map, const std::vector<StemPoints>& stems,
                                                const std::vector<StemFit>& fits) {
  if (stems.size() != fits.size()) {
    throw Error("fit-dbh: " + std::to_string(stems.size()) + " stems but " + std::to_string(fits.size()) +
                " fits");
  }
  const PointField& height = HeightField(map);
  std::vector<StemAxisPosition> axes(stems.size());
  for (size_t i = 0; i < stems.size(); ++i) {
    if (fits[i].base_m.allFinite() && fits[i].axis_direction.z() > 0) {
      axes[i].base_m = fits[i].base_m;
      axes[i].direction = fits[i].axis_direction.normalized();
      continue;
    }
    // No axis: vertical through the stem's points, on the ground under them.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (uint32_t j : stems[i].point_indices) {
      if (j >= map.size() || !std::isfinite(height.values[j])) continue;
      mean += map.xyz[j] - Eigen::Vector3d(0, 0, height.values[j]);
      ++n;
    }
    axes[i].base_m = n > 0 ? Eigen::Vector3d(mean / n)
                           : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return axes;
}

std::vector<int> AssignCrownPoints(const PointCloud& map, const std::vector<uint32_t>& crown_indices,
                                   const std::vector<StemAxisPosition>& axes, double crown_radius_m) {
  const PointField& height = HeightField(map);
  std::vector<int> owner(crown_indices.size(), -1);
  double max_slope = 0, max_h = 0;
  for (const auto& a : axes) max_slope = std::max(max_slope, Slope(a).norm());
  for (uint32_t i : crown_indices) {
    if (i >= map.size()) {
      throw Error("fit-dbh: crown point index " + std::to_string(i) + " outside the map (" +
                  std::to_string(map.size()) + " points)");
    }
    if (std::isfinite(height.values[i])) max_h = std::max(max_h, height.values[i]);
  }
  const int num_bands = std::min(kMaxBands, static_cast<int>(max_h / kBandM) + 1);
  const double cell_m = crown_radius_m + max_slope * 0.5 * kBandM;
  std::vector<BandGrid> bands;
  bands.reserve(static_cast<size_t>(num_bands));
  for (int b = 0; b < num_bands; ++b) {
    std::vector<std::pair<int, Eigen::Vector2d>> xy;
    const double h = (b + 0.5) * kBandM;
    for (size_t s = 0; s < axes.size(); ++s) {
      if (axes[s].base_m.allFinite())
        xy.emplace_back(static_cast<int>(s), axes[s].base_m.head<2>() + h * Slope(axes[s]));
    }
    bands.emplace_back(xy, cell_m);
  }
  const double r2 = crown_radius_m * crown_radius_m;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, crown_indices.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t k = r.begin(); k != r.end(); ++k) {
          const uint32_t i = crown_indices[k];
          const double h = height.values[i];
          if (!std::isfinite(h) || axes.empty()) continue;
          const int b = std::max(0, std::min(num_bands - 1, static_cast<int>(std::floor(h / kBandM))));
          const Eigen::Vector2d p = map.xyz[i].head<2>();
          const double h_axis = std::max(h, 0.0);
          // In the clamped top band the band centre can be far below the point:
          // search around where the axes are at the band centre, widened by the gap.
          const double gap = std::max(0.0, h - (b + 1) * kBandM);
          double best = r2;
          int best_stem = -1;
          const auto consider = [&](int s) {
            const StemAxisPosition& a = axes[static_cast<size_t>(s)];
            if (!a.base_m.allFinite()) return;
            const double d2 = (p - (a.base_m.head<2>() + h_axis * Slope(a))).squaredNorm();
            if (d2 < best || (d2 == best && best_stem >= 0 && s < best_stem)) {
              best = d2;
              best_stem = s;
            }
          };
          if (gap > 0 && max_slope * gap > 0) {
            for (size_t s = 0; s < axes.size(); ++s) consider(static_cast<int>(s));  // rare: scan every stem
          } else {
            bands[static_cast<size_t>(b)].ForNear(p, consider);
          }
          owner[k] = best_stem;
        }
      });
  return owner;
}

std::vector<TreeHeight> EstimateTreeHeights(const PointCloud& map, const std::vector<StemPoints>& stems,
                                            const std::vector<StemFit>& fits,
                                            const std::vector<uint32_t>& crown_indices,
                                            const config::FitDbhOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("fit_dbh." + why);
  const PointField& height = HeightField(map);
  const std::vector<StemAxisPosition> axes = StemAxisPositions(map, stems, fits);
  const std::vector<int> owner = AssignCrownPoints(map, crown_indices, axes, options.crown_radius_m);
  std::vector<std::vector<double>> heights(stems.size());
  std::vector<TreeHeight> out(stems.size());
  for (size_t s = 0; s < stems.size(); ++s) {
    out[s].tree_id = stems[s].tree_id;
    for (uint32_t i : stems[s].point_indices) {
      if (i >= map.size()) {
        throw Error("fit-dbh: tree " + std::to_string(stems[s].tree_id) + ": point index " +
                    std::to_string(i) + " outside the map (" + std::to_string(map.size()) + " points)");
      }
      if (!std::isfinite(height.values[i])) continue;
      heights[s].push_back(height.values[i]);
      ++out[s].num_points;
    }
  }
  for (size_t k = 0; k < crown_indices.size(); ++k) {
    if (owner[k] < 0) continue;
    heights[static_cast<size_t>(owner[k])].push_back(height.values[crown_indices[k]]);
    ++out[static_cast<size_t>(owner[k])].num_crown_points;
  }
  tbb::parallel_for(size_t{0}, stems.size(),
                    [&](size_t s) { out[s].height_m = Percentile(&heights[s], options.height_percentile); });
  return out;
}

}  // namespace forestinv::trees
