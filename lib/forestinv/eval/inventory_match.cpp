#include "forestinv/eval/inventory_match.hpp"

#include <cmath>
#include <unordered_map>

#include "forestinv/core/error.hpp"
#include "forestinv/eval/assignment.hpp"

namespace forestinv::eval {
namespace {

bool Counted(const TruthTree& t, const InventoryMatchOptions& o) {
  if (!t.inventory || !(t.dbh_cm >= o.min_dbh_cm)) return false;
  return std::isnan(t.visible_fraction) || t.visible_fraction >= o.min_visible_fraction;
}

// Truth trees hashed into square cells one radius wide: every tree within the
// radius of a point lies in the point's cell or one of its eight neighbours.
class TruthGrid {
 public:
  TruthGrid(const std::vector<TruthTree>& truth, double cell_m) : cell_m_(cell_m) {
    for (size_t i = 0; i < truth.size(); ++i) {
      if (!std::isfinite(truth[i].x_m) || !std::isfinite(truth[i].y_m)) continue;
      cells_[Key(Cell(truth[i].x_m), Cell(truth[i].y_m))].push_back(static_cast<int>(i));
    }
  }
  template <typename Visit>
  void ForNear(double x_m, double y_m, Visit visit) const {
    if (!std::isfinite(x_m) || !std::isfinite(y_m)) return;
    const int64_t cx = Cell(x_m), cy = Cell(y_m);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (int i : it->second) visit(i);
      }
    }
  }

 private:
  int64_t Cell(double v) const { return static_cast<int64_t>(std::floor(v / cell_m_)); }
  static int64_t Key(int64_t cx, int64_t cy) {  // unsigned shift: a negative one is undefined in C++17
    return static_cast<int64_t>((static_cast<uint64_t>(cx) << 32) ^ (static_cast<uint64_t>(cy) & 0xffffffffULL));
  }
  double cell_m_;
  std::unordered_map<int64_t, std::vector<int>> cells_;
};

struct Moments {
  int n = 0;
  double sum = 0, sum_sq = 0, sum_abs = 0;
  void Add(double e) {
    ++n;
    sum += e;
    sum_sq += e * e;
    sum_abs += std::abs(e);
  }
  double Mean() const { return n > 0 ? sum / n : std::nan(""); }
  double Rmse() const { return n > 0 ? std::sqrt(sum_sq / n) : std::nan(""); }
  double MeanAbs() const { return n > 0 ? sum_abs / n : std::nan(""); }
};

}  // namespace

bool InventoryMatchOptions::Check(std::string* why) const {
  if (!(radius_m > 0) || !std::isfinite(radius_m)) {
    *why = "radius_m must be positive and finite";
    return false;
  }
  if (!(max_dbh_difference_cm > 0)) {
    *why = "max_dbh_difference_cm must be positive (infinite = position only)";
    return false;
  }
  if (!(min_dbh_cm >= 0)) {
    *why = "min_dbh_cm must be ≥ 0";
    return false;
  }
  if (!(min_visible_fraction >= 0 && min_visible_fraction <= 1)) {
    *why = "min_visible_fraction must be within 0..1";
    return false;
  }
  return true;
}

bool HasUsableDbh(const EstimatedTree& tree, const InventoryMatchOptions& options) {
  if (!std::isfinite(tree.dbh_cm)) return false;
  if (options.dbh_from_ok_only) return tree.quality == "ok";
  return tree.quality != "failed" && tree.quality != "few_points" && tree.quality != "no_convergence";
}

InventoryMatchResult MatchInventory(const std::vector<EstimatedTree>& estimated,
                                    const std::vector<TruthTree>& truth,
                                    const InventoryMatchOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("evaluate inventory: " + why);

  // Allowed pairs: within the radius and, when asked, within the DBH limit.
  // Cost = horizontal distance, so among matchings with the most pairs the
  // one with the least summed distance wins.
  const TruthGrid grid(truth, options.radius_m);
  std::vector<AssignmentEdge> edges;
  for (size_t e = 0; e < estimated.size(); ++e) {
    const EstimatedTree& est = estimated[e];
    grid.ForNear(est.x_m, est.y_m, [&](int t) {
      const double d = std::hypot(est.x_m - truth[t].x_m, est.y_m - truth[t].y_m);
      if (d > options.radius_m) return;
      if (std::isfinite(est.dbh_cm) &&
          std::abs(est.dbh_cm - truth[t].dbh_cm) > options.max_dbh_difference_cm) {
        return;
      }
      edges.push_back({static_cast<int>(e), t, d});
    });
  }
  const Assignment a =
      SolveSparseAssignment(static_cast<int>(estimated.size()), static_cast<int>(truth.size()), edges);

  InventoryMatchResult result;
  InventoryMetrics& m = result.metrics;
  Moments position, dbh, height;
  double relative_accuracy_sum = 0;
  for (size_t t = 0; t < truth.size(); ++t) {
    const bool counted = Counted(truth[t], options);
    m.num_truth += counted ? 1 : 0;
    const int e = a.row_of_col[t];
    if (e < 0) {
      if (counted) result.missed_truth.push_back(static_cast<int>(t));
      continue;
    }
    TreeMatch match;
    match.estimate_index = e;
    match.truth_index = static_cast<int>(t);
    match.kind = counted ? MatchKind::kTruePositive : MatchKind::kIgnored;
    match.distance_m = std::hypot(estimated[e].x_m - truth[t].x_m, estimated[e].y_m - truth[t].y_m);
    if (counted) {
      ++m.true_positives;
      position.Add(match.distance_m);
      if (HasUsableDbh(estimated[e], options)) {
        match.dbh_error_cm = estimated[e].dbh_cm - truth[t].dbh_cm;
        dbh.Add(match.dbh_error_cm);
        relative_accuracy_sum += 1.0 - std::abs(match.dbh_error_cm) / truth[t].dbh_cm;
      }
      if (std::isfinite(estimated[e].height_m) && std::isfinite(truth[t].height_m)) {
        match.height_error_m = estimated[e].height_m - truth[t].height_m;
        height.Add(match.height_error_m);
      }
    } else {
      ++m.ignored_estimates;
    }
    result.matches.push_back(match);
  }
  for (size_t e = 0; e < estimated.size(); ++e) {
    if (a.col_of_row[e] >= 0) continue;
    if (std::isfinite(estimated[e].dbh_cm) && estimated[e].dbh_cm < options.min_dbh_cm) {
      ++m.ignored_estimates;
    } else {
      result.false_positive_estimates.push_back(static_cast<int>(e));
    }
  }
  m.false_positives = static_cast<int>(result.false_positive_estimates.size());
  m.false_negatives = static_cast<int>(result.missed_truth.size());
  m.num_estimated = m.true_positives + m.false_positives;
  if (m.num_truth > 0) m.recall = static_cast<double>(m.true_positives) / m.num_truth;
  if (m.num_estimated > 0) m.precision = static_cast<double>(m.true_positives) / m.num_estimated;
  if (m.true_positives > 0) {
    m.f1 = 2.0 * m.precision * m.recall / (m.precision + m.recall);
  } else if (m.num_truth > 0 || m.num_estimated > 0) {
    m.f1 = 0.0;  // nothing found, or everything found is wrong
  }
  m.position_rmse_m = position.Rmse();
  m.num_dbh_pairs = dbh.n;
  m.dbh_rmse_cm = dbh.Rmse();
  m.dbh_bias_cm = dbh.Mean();
  m.dbh_mad_cm = dbh.MeanAbs();
  if (dbh.n > 0) m.dbh_relative_accuracy_pct = 100.0 * relative_accuracy_sum / dbh.n;
  m.num_height_pairs = height.n;
  m.height_rmse_m = height.Rmse();
  m.height_bias_m = height.Mean();
  return result;
}

}  // namespace forestinv::eval
