#pragma once
// Inventory against ground truth: estimated trees matched to truth trees by
// position (optimal assignment within a radius), then detection and DBH /
// height accuracy over the matched pairs.
//
// Which trees count:
// - A truth tree is counted when its DBH is at least min_dbh_cm and (when the
//   truth knows it) its visible_fraction is at least min_visible_fraction.
// - A truth tree marked uncounted (TruthTree::inventory false: a sapling,
//   a dead stem — known to stand in the plot, never an inventory tree) is
//   not counted whatever its DBH.
// - Matching runs against every truth tree, counted or not, so an estimate
//   sitting on an uncounted tree (a thin or unseen stem) is neither a hit nor a
//   false alarm: it is "ignored". So is an unmatched estimate whose DBH is
//   known and below min_dbh_cm — it reports a stem under the inventory
//   threshold, which truth lists need not hold.
// - Estimates with a failed quality or no DBH still count for detection (a
//   stem was found); they add nothing to the DBH errors. "Failed" is quality
//   "failed", "few_points" or "no_convergence", and any quality but "ok" when
//   dbh_from_ok_only is set.
//
// DBH figures follow the paper: RMSE, bias (mean of estimate − truth), mean
// absolute deviation, and mean relative accuracy = mean over matched trees of
// (1 − |dbh_est − dbh_true| / dbh_true), in per cent.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace forestinv::eval {

struct EstimatedTree {
  int64_t tree_id = 0;
  double x_m = 0, y_m = 0;
  double dbh_cm = std::numeric_limits<double>::quiet_NaN();    // NaN: no DBH
  double height_m = std::numeric_limits<double>::quiet_NaN();  // NaN: no height
  std::string quality = "ok";
};

struct TruthTree {
  int64_t tree_id = 0;
  double x_m = 0, y_m = 0;
  double dbh_cm = 0;
  double height_m = std::numeric_limits<double>::quiet_NaN();
  // Share of the stem's breast-height girth the survey saw (0..1); NaN when
  // the truth does not say.
  double visible_fraction = std::numeric_limits<double>::quiet_NaN();
  // False: stands in the plot but is not an inventory tree (never counted).
  bool inventory = true;
};

struct InventoryMatchOptions {
  double radius_m = 0.5;  // largest horizontal distance of a matched pair
  // Largest |dbh_est − dbh_true| of a matched pair (cm); infinite = position
  // only. Pairs where the estimate has no DBH are judged by position alone.
  double max_dbh_difference_cm = std::numeric_limits<double>::infinity();
  double min_dbh_cm = 7.0;            // truth trees thinner than this are not counted
  double min_visible_fraction = 0.0;  // truth trees seen less than this are not counted
  bool dbh_from_ok_only = false;      // DBH errors only from estimates with quality "ok"
  bool Check(std::string* why) const;
};

enum class MatchKind {
  kTruePositive,  // estimate matched to a counted truth tree
  kIgnored,       // matched to an uncounted truth tree
};

struct TreeMatch {
  int estimate_index = -1;  // into the estimated trees
  int truth_index = -1;     // into the truth trees
  MatchKind kind = MatchKind::kTruePositive;
  double distance_m = 0;
  // Estimate − truth; NaN when the pair adds nothing to that figure.
  double dbh_error_cm = std::numeric_limits<double>::quiet_NaN();
  double height_error_m = std::numeric_limits<double>::quiet_NaN();
};

// Mean, RMSE etc. over zero pairs are NaN.
struct InventoryMetrics {
  int num_truth = 0;      // counted truth trees
  int num_estimated = 0;  // estimates not ignored = true + false positives
  int true_positives = 0, false_positives = 0, false_negatives = 0;
  int ignored_estimates = 0;
  double recall = std::numeric_limits<double>::quiet_NaN();
  double precision = std::numeric_limits<double>::quiet_NaN();
  double f1 = std::numeric_limits<double>::quiet_NaN();
  double position_rmse_m = std::numeric_limits<double>::quiet_NaN();  // over true positives
  int num_dbh_pairs = 0;
  double dbh_rmse_cm = std::numeric_limits<double>::quiet_NaN();
  double dbh_bias_cm = std::numeric_limits<double>::quiet_NaN();
  double dbh_mad_cm = std::numeric_limits<double>::quiet_NaN();  // mean |error|
  double dbh_relative_accuracy_pct = std::numeric_limits<double>::quiet_NaN();
  int num_height_pairs = 0;
  double height_rmse_m = std::numeric_limits<double>::quiet_NaN();
  double height_bias_m = std::numeric_limits<double>::quiet_NaN();
};

struct InventoryMatchResult {
  InventoryMetrics metrics;
  std::vector<TreeMatch> matches;             // ordered by truth index
  std::vector<int> missed_truth;              // counted truth trees left unmatched (indices)
  std::vector<int> false_positive_estimates;  // estimates matched to nothing and not ignored
};

// Throws Error when the options fail Check.
InventoryMatchResult MatchInventory(const std::vector<EstimatedTree>& estimated,
                                    const std::vector<TruthTree>& truth,
                                    const InventoryMatchOptions& options = {});

// True when the estimate's DBH may enter the DBH errors (see above).
bool HasUsableDbh(const EstimatedTree& tree, const InventoryMatchOptions& options);

}  // namespace forestinv::eval
