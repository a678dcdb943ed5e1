#include "forestinv/sim/placement.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "forestinv/sim/scene_random.hpp"

namespace forestinv::sim {
namespace {

constexpr int kAttemptsPerStem = 400;
constexpr double kOffspringPerCluster = 6.0;
constexpr double kRegularJitter = 0.08;  // σ of the grid jitter as a fraction of the spacing

// Accepted points hashed on a grid of cell ≥ spacing, so a spacing test
// looks at the 3 × 3 neighbouring cells only.
class SpacingGrid {
 public:
  explicit SpacingGrid(double spacing_m) : spacing_m_(spacing_m), cell_m_(std::max(spacing_m, 0.5)) {}

  bool Free(const Eigen::Vector2d& p) const {
    if (spacing_m_ <= 0) return true;
    const int64_t cx = Cell(p.x()), cy = Cell(p.y());
    for (int64_t dy = -1; dy <= 1; ++dy) {
      for (int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const Eigen::Vector2d& q : it->second) {
          if ((q - p).squaredNorm() < spacing_m_ * spacing_m_) return false;
        }
      }
    }
    return true;
  }
  void Add(const Eigen::Vector2d& p) { cells_[Key(Cell(p.x()), Cell(p.y()))].push_back(p); }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }
  static uint64_t Key(int64_t x, int64_t y) {
    return (static_cast<uint64_t>(x) << 32) ^ (static_cast<uint64_t>(y) & 0xffffffffULL);
  }
  double spacing_m_, cell_m_;
  std::unordered_map<uint64_t, std::vector<Eigen::Vector2d>> cells_;
};

struct Plot {
  double hx, hy;  // half sizes (m)
  bool Contains(const Eigen::Vector2d& p) const { return std::abs(p.x()) <= hx && std::abs(p.y()) <= hy; }
  double AreaHa() const { return 4 * hx * hy / 1e4; }
};

// Shared acceptance rule: inside the plot, clear of the corridor, spaced.
class Acceptor {
 public:
  Acceptor(const Plot& plot, const KeepOutCorridor& corridor, double clearance_m, double spacing_m)
      : plot_(plot), corridor_(corridor), clearance_m_(clearance_m), grid_(spacing_m) {}
  bool TryAdd(const Eigen::Vector2d& p, std::vector<Eigen::Vector2d>* out) {
    if (!plot_.Contains(p) || corridor_.Blocks(p, clearance_m_) || !grid_.Free(p)) return false;
    grid_.Add(p);
    out->push_back(p);
    return true;
  }

 private:
  Plot plot_;
  const KeepOutCorridor& corridor_;
  double clearance_m_;
  SpacingGrid grid_;
};

std::vector<Eigen::Vector2d> PlaceRandom(const Plot& plot, int64_t count, Acceptor* acceptor, SceneRng* rng) {
  std::vector<Eigen::Vector2d> out;
  for (int64_t attempt = 0; attempt < count * kAttemptsPerStem && static_cast<int64_t>(out.size()) < count;
       ++attempt) {
    acceptor->TryAdd({rng->Uniform(-plot.hx, plot.hx), rng->Uniform(-plot.hy, plot.hy)}, &out);
  }
  return out;
}

std::vector<Eigen::Vector2d> PlaceRegular(const Plot& plot, double density_per_ha, Acceptor* acceptor,
                                          SceneRng* rng) {
  std::vector<Eigen::Vector2d> out;
  const double spacing = std::sqrt(1e4 / density_per_ha);
  // A seeded offset so the plot edge does not always cut the grid the same way.
  const double ox = rng->Uniform(0, spacing), oy = rng->Uniform(0, spacing);
  const auto first_x = static_cast<int64_t>(std::floor((-plot.hx - ox) / spacing));
  const auto first_y = static_cast<int64_t>(std::floor((-plot.hy - oy) / spacing));
  for (int64_t j = first_y; oy + j * spacing <= plot.hy + spacing; ++j) {
    for (int64_t i = first_x; ox + i * spacing <= plot.hx + spacing; ++i) {
      const Eigen::Vector2d node(ox + i * spacing, oy + j * spacing);
      if (!plot.Contains(node)) continue;
      // Planting error: a few tries with jitter, then the node itself (which
      // may still be refused, e.g. in the corridor).
      bool placed = false;
      for (int k = 0; k < 8 && !placed; ++k) {
        // One draw per statement (argument order is unspecified), last-first as g++ did.
        const double jy = rng->Normal(), jx = rng->Normal();
        const Eigen::Vector2d jitter(jx, jy);
        const Eigen::Vector2d d =
            (kRegularJitter * spacing * jitter).cwiseMax(-0.3 * spacing).cwiseMin(0.3 * spacing);
        placed = acceptor->TryAdd(node + d, &out);
      }
      if (!placed) acceptor->TryAdd(node, &out);
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> PlaceClustered(const Plot& plot, double density_per_ha, int64_t count,
                                            Acceptor* acceptor, SceneRng* rng) {
  std::vector<Eigen::Vector2d> out;
  const double parent_density_per_m2 = density_per_ha / kOffspringPerCluster / 1e4;
  // Cluster σ: a fifth of the mean parent spacing gives visible clumps with
  // gaps between them (Thomas 1949; Illian et al. 2008, §6.3).
  const double sigma = 0.2 / std::sqrt(parent_density_per_m2);
  // Parents also outside the plot (by 3σ), so edge clusters are not thinned.
  const double px = plot.hx + 3 * sigma, py = plot.hy + 3 * sigma;
  const int64_t num_parents = std::max<int64_t>(1, rng->Count(parent_density_per_m2 * 4 * px * py));
  std::vector<Eigen::Vector2d> parents;
  for (int64_t i = 0; i < num_parents; ++i) {
    const double y = rng->Uniform(-py, py), x = rng->Uniform(-px, px);  // last-first, as g++ did
    parents.emplace_back(x, y);
  }
  for (int64_t attempt = 0; attempt < count * kAttemptsPerStem && static_cast<int64_t>(out.size()) < count;
       ++attempt) {
    const Eigen::Vector2d& parent = parents[rng->Index(parents.size())];
    const double dy = rng->Normal(), dx = rng->Normal();  // last-first, as g++ did
    acceptor->TryAdd(parent + sigma * Eigen::Vector2d(dx, dy), &out);
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> PlaceStems(const config::SceneOptions& options, const KeepOutCorridor& corridor,
                                        double stem_clearance_m, uint64_t seed) {
  if (options.density_stems_per_ha <= 0) return {};
  SceneRng rng(seed, SceneStream::kPlacement, 0);
  const Plot plot{options.plot_size_x_m / 2, options.plot_size_y_m / 2};
  Acceptor acceptor(plot, corridor, stem_clearance_m, options.min_spacing_m);
  const int64_t count = std::llround(options.density_stems_per_ha * plot.AreaHa());
  if (options.placement == "regular") {
    return PlaceRegular(plot, options.density_stems_per_ha, &acceptor, &rng);
  }
  if (options.placement == "clustered") {
    return PlaceClustered(plot, options.density_stems_per_ha, count, &acceptor, &rng);
  }
  return PlaceRandom(plot, count, &acceptor, &rng);
}

}  // namespace forestinv::sim
