#include "forestinv/segment/stem_tracking.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_map>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"

namespace forestinv::segment {

namespace {

constexpr uint8_t kTrunk = static_cast<uint8_t>(SemanticClass::kTrunk);
constexpr uint8_t kGround = static_cast<uint8_t>(SemanticClass::kGround);

uint64_t CellKey(int64_t x, int64_t y) {
  return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
}

// The points in vertical columns of cell_m, sorted by z within each column:
// a slab of a cylinder is a few binary searches.
class ColumnIndex {
 public:
  // Only the points `use` says yes to.
  ColumnIndex(const std::vector<Eigen::Vector3d>& points, const std::vector<bool>& use, double cell_m)
      : points_(points), cell_m_(cell_m) {
    struct Entry {
      uint64_t key;
      double z;
      uint32_t index;
    };
    std::vector<Entry> entries;
    for (size_t i = 0; i < points.size(); ++i) {
      if (!use[i]) continue;
      entries.push_back({CellKey(Cell(points[i].x()), Cell(points[i].y())), points[i].z(), static_cast<uint32_t>(i)});
    }
    tbb::parallel_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      if (a.key != b.key) return a.key < b.key;
      if (a.z != b.z) return a.z < b.z;
      return a.index < b.index;
    });
    order_.resize(entries.size());
    for (size_t i = 0; i < entries.size(); ++i) order_[i] = entries[i].index;
    for (size_t i = 0; i < entries.size();) {
      size_t j = i;
      while (j < entries.size() && entries[j].key == entries[i].key) ++j;
      columns_[entries[i].key] = {static_cast<uint32_t>(i), static_cast<uint32_t>(j)};
      i = j;
    }
  }

  // Indices of the points with z in [z0, z1) and horizontal distance to c below radius.
  void Slab(const Eigen::Vector2d& c, double radius, double z0, double z1, std::vector<uint32_t>* out) const {
    out->clear();
    const int64_t x0 = Cell(c.x() - radius), x1 = Cell(c.x() + radius);
    const int64_t y0 = Cell(c.y() - radius), y1 = Cell(c.y() + radius);
    const double r_sq = radius * radius;
    for (int64_t x = x0; x <= x1; ++x) {
      for (int64_t y = y0; y <= y1; ++y) {
        const auto it = columns_.find(CellKey(x, y));
        if (it == columns_.end()) continue;
        const auto first = order_.begin() + it->second.first, last = order_.begin() + it->second.second;
        auto p = std::lower_bound(first, last, z0, [&](uint32_t i, double z) { return points_[i].z() < z; });
        for (; p != last && points_[*p].z() < z1; ++p) {
          if ((points_[*p].head<2>() - c).squaredNorm() < r_sq) out->push_back(*p);
        }
      }
    }
    std::sort(out->begin(), out->end());
  }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }

  const std::vector<Eigen::Vector3d>& points_;
  double cell_m_;
  std::vector<uint32_t> order_;
  std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> columns_;
};

struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0;
};

// Algebraic (Kåsa) circle through the points, about their mean for conditioning.
bool FitCircleAlgebraic(const std::vector<Eigen::Vector2d>& p, Circle* out) {
  if (p.size() < 3) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : p) mean += q;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& q : p) {
    const Eigen::Vector2d d = q - mean;
    const Eigen::Vector3d row(d.x(), d.y(), 1.0);
    a += row * row.transpose();
    b -= row * d.squaredNorm();
  }
  const Eigen::Vector3d s = a.ldlt().solve(b);
  if (!s.allFinite()) return false;
  const Eigen::Vector2d c(-0.5 * s.x(), -0.5 * s.y());
  const double r_sq = c.squaredNorm() - s.z();
  if (!(r_sq > 0)) return false;
  out->centre = mean + c;
  out->radius = std::sqrt(r_sq);
  return true;
}

// The circle through three points, when they are not (nearly) collinear.
bool CircleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, Circle* out) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-12) return false;
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d centre(a.x() + (ac.y() * ab2 - ab.y() * ac2) / d, a.y() + (ab.x() * ac2 - ac.x() * ab2) / d);
  out->centre = centre;
  out->radius = (a - centre).norm();
  return true;
}

// A seed's circle despite what else its columns caught (a shrub's or a
// neighbour's points called trunk): the three-point circle that most points
// lie within tol of, over `tries` deterministic draws, then refitted on those
// points. False when no circle of a stem's radius holds at least 10 points
// and 40 % of them.
bool FitSeedCircle(const std::vector<Eigen::Vector2d>& p, double tol, double min_radius, uint64_t seed, Circle* out) {
  constexpr int kTries = 200;
  constexpr double kMaxRadiusM = 1.5;
  if (p.size() < 10) return false;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, p.size() - 1);
  size_t best_count = 0;
  Circle best;
  for (int t = 0; t < kTries; ++t) {
    Circle c;
    if (!CircleThrough(p[pick(rng)], p[pick(rng)], p[pick(rng)], &c)) continue;
    if (!(c.radius >= min_radius && c.radius <= kMaxRadiusM)) continue;
    size_t count = 0;
    for (const auto& q : p) count += std::abs((q - c.centre).norm() - c.radius) <= tol;
    if (count > best_count) {
      best_count = count;
      best = c;
    }
  }
  if (best_count < 10 || static_cast<double>(best_count) < 0.4 * static_cast<double>(p.size())) return false;
  for (int it = 0; it < 2; ++it) {
    std::vector<Eigen::Vector2d> in;
    for (const auto& q : p) {
      if (std::abs((q - best.centre).norm() - best.radius) <= tol) in.push_back(q);
    }
    Circle refit;
    if (in.size() < 10 || !FitCircleAlgebraic(in, &refit)) break;
    best = refit;
  }
  if (!(best.radius >= min_radius && best.radius <= kMaxRadiusM)) return false;
  *out = best;
  return true;
}

// Angle spanned by the points around c: 360° minus the largest empty gap.
double ArcDeg(const std::vector<Eigen::Vector2d>& p, const Eigen::Vector2d& c) {
  if (p.size() < 2) return 0;
  std::vector<double> a(p.size());
  for (size_t i = 0; i < p.size(); ++i) a[i] = std::atan2(p[i].y() - c.y(), p[i].x() - c.x());
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2 * M_PI - a.back();
  for (size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
  return (2 * M_PI - gap) * 180.0 / M_PI;
}

struct SlabFit {
  bool accepted = false;
  Circle circle;
  std::vector<uint32_t> on_circle;  // candidate indices within tolerance of the circle
};

// How far a slab's circle may differ from the one predicted from its neighbour.
struct SlabRule {
  double sigma_radius;  // prior on the radius, a fraction of the predicted one
  double min_radius_ratio, max_radius_ratio;
  size_t min_points;  // on the circle
  // Points just outside the bark (tolerance_m to 3 × that beyond the circle),
  // at most this many per point on it: a stem's foot inside a shrub is not
  // followed, the leaves pressed against it would go with it.
  double max_around_ratio;
};
// Up the stem: half-metre slabs, tapering slowly, leaves around it or not (in
// a crown they always are). Down to the ground: thin slabs (the root flare
// widens the stem by a fifth or more over its last 30 cm), so each may widen
// more, but only while the bark stands clear: on simulated paper-birch-25m a
// stem whose lowest 1.4 m stand in a shrub, followed down through it, took
// the shrub's leaves into its breast-height slices and read 1.9 cm too
// thick (0.25: 0.1 cm too thin, as without tracking).
constexpr SlabRule kUpRule{0.1, 0.6, 1.15, 12, 1e9};
constexpr SlabRule kDownRule{0.15, 0.85, 1.3, 8, 0.25};
constexpr double kDownSliceM = 0.1;
// Below this height above the ground a point on a stem's circle is left as it
// is: where bark meets litter the two are not told apart by a circle.
constexpr double kMinBaseHeightM = 0.02;

// Gauss–Newton on the distances of the points to the circle, with priors
// that keep the centre within ~5 cm and the radius near the prediction: a
// slab in a crown may show a stem from one side only, and an arc of a few
// points alone leaves centre and radius trading off freely.
SlabFit FitSlab(const std::vector<Eigen::Vector3d>& points, const std::vector<uint32_t>& candidates,
                const Circle& predicted, const SlabRule& rule, const StemTrackingOptions& o) {
  SlabFit fit;
  const double tol = o.tolerance_m;
  const double sigma_point = 0.5 * tol, sigma_centre = 0.05, sigma_radius = rule.sigma_radius * predicted.radius;
  Circle c = predicted;
  std::vector<Eigen::Vector2d> in;
  for (int it = 0; it < 5; ++it) {
    // The first pass looks wide (the prediction may be off by the lean); then the bark shell.
    const double gate = it == 0 ? std::max(2 * tol, 0.35 * predicted.radius) : 2 * tol;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    int n = 0;
    for (uint32_t i : candidates) {
      const Eigen::Vector2d d = points[i].head<2>() - c.centre;
      const double dist = d.norm();
      const double e = dist - c.radius;
      if (std::abs(e) > gate || dist < 1e-9) continue;
      const Eigen::Vector3d j(-d.x() / dist, -d.y() / dist, -1.0);
      h += j * j.transpose();
      g += j * e;
      ++n;
    }
    if (n < 3) return fit;
    h /= sigma_point * sigma_point;
    g /= sigma_point * sigma_point;
    const Eigen::Vector3d prior_e(c.centre.x() - predicted.centre.x(), c.centre.y() - predicted.centre.y(),
                                  c.radius - predicted.radius);
    const Eigen::Vector3d prior_w(1 / (sigma_centre * sigma_centre), 1 / (sigma_centre * sigma_centre),
                                  1 / (sigma_radius * sigma_radius));
    h.diagonal() += prior_w;
    g += prior_w.cwiseProduct(prior_e);
    const Eigen::Vector3d step = -h.ldlt().solve(g);
    if (!step.allFinite()) return fit;
    c.centre += step.head<2>();
    c.radius += step.z();
    if (!(c.radius > 0)) return fit;
  }
  // Accept: enough bark on the circle, over enough of its arc, fitting tight,
  // nothing inside, and a radius the stem below can taper to.
  double sum_sq = 0;
  size_t inside = 0, around = 0;
  for (uint32_t i : candidates) {
    const double dist = (points[i].head<2>() - c.centre).norm();
    const double e = dist - c.radius;
    if (std::abs(e) <= tol) {
      fit.on_circle.push_back(i);
      in.push_back(points[i].head<2>());
      sum_sq += e * e;
    } else if (dist < c.radius - 2 * tol) {
      ++inside;
    } else if (e > tol && e <= 3 * tol) {
      ++around;
    }
  }
  const size_t n = fit.on_circle.size();
  fit.circle = c;
  fit.accepted = n >= rule.min_points && std::sqrt(sum_sq / static_cast<double>(n)) <= 0.6 * tol &&
                 static_cast<double>(inside) <= 0.25 * static_cast<double>(n) && ArcDeg(in, c.centre) >= 60.0 &&
                 c.radius <= rule.max_radius_ratio * predicted.radius &&
                 c.radius >= rule.min_radius_ratio * predicted.radius &&
                 static_cast<double>(around) <= rule.max_around_ratio * static_cast<double>(n);
  return fit;
}

// The seed points of each stem: trunk points in the seed band, grouped by
// the 10 cm columns they fall in, columns that touch (8-neighbours) joined.
std::vector<std::vector<uint32_t>> Seeds(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_m,
                                         const std::vector<uint8_t>& labels, const StemTrackingOptions& o) {
  constexpr double kCell = 0.1;
  std::unordered_map<uint64_t, uint32_t> cell_index;
  std::vector<uint64_t> cells;
  std::vector<std::vector<uint32_t>> cell_points;
  for (size_t i = 0; i < points.size(); ++i) {
    const float h = height_m[i];
    if (labels[i] != kTrunk || !(h >= o.seed_min_height_m && h <= o.seed_max_height_m)) continue;
    const uint64_t key = CellKey(static_cast<int64_t>(std::floor(points[i].x() / kCell)),
                                 static_cast<int64_t>(std::floor(points[i].y() / kCell)));
    auto [it, added] = cell_index.emplace(key, static_cast<uint32_t>(cells.size()));
    if (added) {
      cells.push_back(key);
      cell_points.emplace_back();
    }
    cell_points[it->second].push_back(static_cast<uint32_t>(i));
  }
  // Union–find with the smallest cell number as root: the grouping depends only on the input.
  std::vector<uint32_t> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (size_t c = 0; c < cells.size(); ++c) {
    const auto x = static_cast<int32_t>(cells[c] >> 32), y = static_cast<int32_t>(cells[c] & 0xffffffffu);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        const auto it = cell_index.find(CellKey(x + dx, y + dy));
        if (it == cell_index.end()) continue;
        uint32_t a = find(static_cast<uint32_t>(c)), b = find(it->second);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
  }
  std::unordered_map<uint32_t, size_t> seed_of_root;
  std::vector<std::vector<uint32_t>> seeds;
  for (size_t c = 0; c < cells.size(); ++c) {
    const uint32_t root = find(static_cast<uint32_t>(c));
    auto [it, added] = seed_of_root.emplace(root, seeds.size());
    if (added) seeds.emplace_back();
    auto& s = seeds[it->second];
    s.insert(s.end(), cell_points[c].begin(), cell_points[c].end());
  }
  std::vector<std::vector<uint32_t>> kept;
  for (auto& s : seeds) {
    if (s.size() < static_cast<size_t>(o.min_seed_points)) continue;
    std::sort(s.begin(), s.end());
    kept.push_back(std::move(s));
  }
  // In the order of each seed's first point: the same for any hash layout.
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return kept;
}

struct Track {
  std::vector<uint32_t> on_stem;
  size_t slabs = 0;
  double highest_m = 0;
};

// One stem, from its seed up into the crown and down to the ground.
Track FollowStem(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_m,
                 const std::vector<uint8_t>& labels, const std::vector<uint32_t>& seed, const ColumnIndex& index,
                 const StemTrackingOptions& o) {
  Track track;
  // The stem's circle and lean from the seed's lower and upper halves.
  const double mid = 0.5 * (o.seed_min_height_m + o.seed_max_height_m);
  std::vector<Eigen::Vector2d> lower, upper;
  double z_lower = 0, z_upper = 0, z_top = -1e300, z_bottom = 1e300, ground_z = 0;
  for (uint32_t i : seed) {
    const Eigen::Vector3d& p = points[i];
    if (height_m[i] < mid) {
      lower.push_back(p.head<2>());
      z_lower += p.z();
    } else {
      upper.push_back(p.head<2>());
      z_upper += p.z();
    }
    z_top = std::max(z_top, p.z());
    z_bottom = std::min(z_bottom, p.z());
    ground_z += p.z() - height_m[i];
  }
  ground_z /= static_cast<double>(seed.size());
  Circle low, up;
  const double tol = o.tolerance_m;
  if (!FitSeedCircle(upper, tol, o.min_radius_m, seed.front(), &up)) return track;
  z_upper /= static_cast<double>(upper.size());
  Eigen::Vector2d lean = Eigen::Vector2d::Zero();  // horizontal shift per metre of height
  const bool have_low = FitSeedCircle(lower, tol, o.min_radius_m, seed.back(), &low);
  if (have_low) {
    z_lower /= static_cast<double>(lower.size());
    if (z_upper - z_lower > 0.3) lean = (up.centre - low.centre) / (z_upper - z_lower);
  }
  const double kMaxLean = 0.5;
  if (lean.norm() > kMaxLean) lean *= kMaxLean / lean.norm();
  const Eigen::Vector2d seed_lean = lean;

  std::vector<uint32_t> candidates, usable;
  // Up from the seed's top into the crown, over anything but ground.
  Circle circle = up;
  double z_circle = z_upper;
  int misses = 0;
  for (double z0 = z_top; misses < o.max_gap_slices; z0 += o.slice_m) {
    const double z_mid = z0 + 0.5 * o.slice_m;
    Circle predicted = circle;
    predicted.centre += lean * (z_mid - z_circle);
    index.Slab(predicted.centre, predicted.radius + 0.2, z0, z0 + o.slice_m, &candidates);
    if (candidates.empty() && misses + 1 >= o.max_gap_slices) break;
    usable.clear();
    for (uint32_t i : candidates) {
      if (labels[i] != kGround) usable.push_back(i);
    }
    const SlabFit fit = FitSlab(points, usable, predicted, kUpRule, o);
    if (!fit.accepted) {
      ++misses;
      continue;
    }
    misses = 0;
    const Eigen::Vector2d measured = (fit.circle.centre - circle.centre) / (z_mid - z_circle);
    lean = 0.5 * lean + 0.5 * measured;
    if (lean.norm() > kMaxLean) lean *= kMaxLean / lean.norm();
    circle = fit.circle;
    z_circle = z_mid;
    track.on_stem.insert(track.on_stem.end(), fit.on_circle.begin(), fit.on_circle.end());
    ++track.slabs;
    track.highest_m = std::max(track.highest_m, z_mid - ground_z);
    if (circle.radius < o.min_radius_m) break;
  }
  // Down from the seed's bottom to the ground, where the segmenters call
  // the stem's foot ground or leaves (any class, above kMinBaseHeightM).
  if (have_low) {
    circle = low;
    z_circle = z_lower;
    lean = seed_lean;
    for (double z1 = z_bottom; z1 > ground_z; z1 -= kDownSliceM) {
      const double z_mid = z1 - 0.5 * kDownSliceM;
      Circle predicted = circle;
      predicted.centre += lean * (z_mid - z_circle);
      index.Slab(predicted.centre, predicted.radius + 0.2, z1 - kDownSliceM, z1, &candidates);
      usable.clear();
      for (uint32_t i : candidates) {
        if (height_m[i] >= kMinBaseHeightM) usable.push_back(i);
      }
      const SlabFit fit = FitSlab(points, usable, predicted, kDownRule, o);
      if (!fit.accepted) break;
      circle = fit.circle;
      z_circle = z_mid;
      track.on_stem.insert(track.on_stem.end(), fit.on_circle.begin(), fit.on_circle.end());
      ++track.slabs;
    }
  }
  return track;
}

}  // namespace

StemTrackingOptions StemTrackingOptionsOf(const config::SegmentOptions& options) {
  StemTrackingOptions o;
  o.slice_m = options.stem_tracking_slice_m;
  o.tolerance_m = options.stem_tracking_tolerance_m;
  o.max_gap_slices = options.stem_tracking_max_gap;
  return o;
}

StemTrackingStats TrackStems(const std::vector<Eigen::Vector3d>& points, const std::vector<float>& height_m,
                             const StemTrackingOptions& o, std::vector<uint8_t>* labels) {
  if (height_m.size() != points.size() || labels->size() != points.size()) {
    throw Error("stem tracking: points, heights and labels differ in number");
  }
  if (!(o.slice_m > 0) || !(o.tolerance_m > 0) || o.max_gap_slices < 1 || !(o.seed_max_height_m > o.seed_min_height_m)) {
    throw Error("stem tracking: slice and tolerance must be > 0, the gap at least 1 and the seed band not empty");
  }
  StemTrackingStats stats;
  const std::vector<std::vector<uint32_t>> seeds = Seeds(points, height_m, *labels, o);
  stats.stems = seeds.size();
  if (seeds.empty()) return stats;
  // Stems are followed over anything above the ground (or of unknown height).
  std::vector<bool> above_ground(points.size());
  for (size_t i = 0; i < points.size(); ++i) above_ground[i] = !(height_m[i] < kMinBaseHeightM);
  const ColumnIndex index(points, above_ground, 0.2);
  std::vector<Track> tracks(seeds.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, seeds.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t s = r.begin(); s != r.end(); ++s) tracks[s] = FollowStem(points, height_m, *labels, seeds[s], index, o);
  });
  for (const Track& t : tracks) {
    stats.slabs_accepted += t.slabs;
    stats.highest_circle_m = std::max(stats.highest_circle_m, t.highest_m);
    for (uint32_t i : t.on_stem) {
      if ((*labels)[i] == kTrunk) continue;  // (two stems may share a point)
      (*labels)[i] = kTrunk;
      ++stats.points_relabelled;
    }
  }
  return stats;
}

}  // namespace forestinv::segment
