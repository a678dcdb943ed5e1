#include "forestinv/eval/inventory_match.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TruthTree Truth(int64_t id, double x, double dbh, double height, double visible = kNaN) {
  TruthTree t;
  t.tree_id = id;
  t.x_m = x;
  t.y_m = 0;
  t.dbh_cm = dbh;
  t.height_m = height;
  t.visible_fraction = visible;
  return t;
}

EstimatedTree Estimate(int64_t id, double x, double y, double dbh, double height,
                       std::string quality = "ok") {
  EstimatedTree e;
  e.tree_id = id;
  e.x_m = x;
  e.y_m = y;
  e.dbh_cm = dbh;
  e.height_m = height;
  e.quality = std::move(quality);
  return e;
}

// Six truth trees along a line and eight estimates; every figure below is
// worked out by hand in the comments.
struct Fixture {
  std::vector<TruthTree> truth = {
      Truth(0, 0, 20, 15),        // found by E0 at 0.5 m (exactly the radius)
      Truth(1, 5, 30, 20),        // E1 at 0.2 m wins over E6 at 0.3 m
      Truth(2, 10, 5, 4),         // 5 cm: not counted; E2 on it is ignored
      Truth(3, 15, 25, 18, 0.1),  // barely seen; counted unless min_visible_fraction > 0.1
      Truth(4, 20, 12, 10),       // missed
      Truth(5, 25, 15, kNaN),     // found by E7, whose DBH failed
  };
  std::vector<EstimatedTree> estimated = {
      Estimate(100, 0.3, 0.4, 21, 16),                      // +1 cm, +1 m
      Estimate(101, 5, 0.2, 29, 19),                        // −1 cm, −1 m
      Estimate(102, 10.1, 0, 5.5, 4),                       // ignored (uncounted truth)
      Estimate(103, 15, 0.1, 24, kNaN, "partial_arc"),      // −1 cm, no height
      Estimate(104, 30, 0, 10, 9),                          // false positive
      Estimate(105, 40, 0, 4, 3),                           // unmatched but under 7 cm: ignored
      Estimate(106, 5.3, 0, kNaN, kNaN, "no_convergence"),  // loses T1 to E1: false positive
      Estimate(107, 25, 0.1, 18, 12, "few_points"),         // detection yes, DBH error no
  };
};

TEST(InventoryMatchTest, HandCheckedPlot) {
  const Fixture f;
  const InventoryMatchResult r = MatchInventory(f.estimated, f.truth);
  const InventoryMetrics& m = r.metrics;
  EXPECT_EQ(m.num_truth, 5);
  EXPECT_EQ(m.true_positives, 4);
  EXPECT_EQ(m.false_negatives, 1);
  EXPECT_EQ(m.false_positives, 2);
  EXPECT_EQ(m.ignored_estimates, 2);
  EXPECT_EQ(m.num_estimated, 6);
  EXPECT_DOUBLE_EQ(m.recall, 0.8);
  EXPECT_DOUBLE_EQ(m.precision, 4.0 / 6.0);
  EXPECT_NEAR(m.f1, 8.0 / 11.0, 1e-12);
  EXPECT_NEAR(m.position_rmse_m, std::sqrt((0.25 + 0.04 + 0.01 + 0.01) / 4), 1e-12);
  EXPECT_EQ(m.num_dbh_pairs, 3);
  EXPECT_NEAR(m.dbh_rmse_cm, 1.0, 1e-12);
  EXPECT_NEAR(m.dbh_bias_cm, -1.0 / 3, 1e-12);
  EXPECT_NEAR(m.dbh_mad_cm, 1.0, 1e-12);
  EXPECT_NEAR(m.dbh_relative_accuracy_pct, 100 * (0.95 + (1 - 1.0 / 30) + 0.96) / 3, 1e-9);
  EXPECT_EQ(m.num_height_pairs, 2);
  EXPECT_NEAR(m.height_rmse_m, 1.0, 1e-12);
  EXPECT_NEAR(m.height_bias_m, 0.0, 1e-12);

  EXPECT_EQ(r.missed_truth, std::vector<int>{4});
  EXPECT_EQ(r.false_positive_estimates, (std::vector<int>{4, 6}));
  ASSERT_EQ(r.matches.size(), 5u);
  const std::vector<std::pair<int, int>> expected = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {7, 5}};
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(r.matches[k].estimate_index, expected[k].first);
    EXPECT_EQ(r.matches[k].truth_index, expected[k].second);
  }
  EXPECT_EQ(r.matches[2].kind, MatchKind::kIgnored);
  EXPECT_NEAR(r.matches[0].dbh_error_cm, 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(r.matches[4].dbh_error_cm));  // few_points
}

TEST(InventoryMatchTest, VisibilityRadiusAndDbhLimitChangeTheCount) {
  const Fixture f;
  InventoryMatchOptions o;
  o.min_visible_fraction = 0.5;  // T3 no longer counted, E3 on it ignored
  InventoryMetrics m = MatchInventory(f.estimated, f.truth, o).metrics;
  EXPECT_EQ(m.num_truth, 4);
  EXPECT_EQ(m.true_positives, 3);
  EXPECT_EQ(m.ignored_estimates, 3);
  EXPECT_DOUBLE_EQ(m.precision, 3.0 / 5.0);

  o = InventoryMatchOptions();
  o.radius_m = 0.45;  // E0 at 0.5 m drops out and becomes a false positive
  m = MatchInventory(f.estimated, f.truth, o).metrics;
  EXPECT_EQ(m.true_positives, 3);
  EXPECT_EQ(m.false_positives, 3);

  o = InventoryMatchOptions();
  o.max_dbh_difference_cm = 0.5;  // every DBH is 1 cm or more off; E6 (no DBH) takes T1
  const InventoryMatchResult r = MatchInventory(f.estimated, f.truth, o);
  EXPECT_EQ(r.metrics.true_positives, 1);
  ASSERT_EQ(r.matches.size(), 2u);
  EXPECT_EQ(r.matches[0].estimate_index, 6);
  EXPECT_EQ(r.matches[1].estimate_index, 2);  // 5.5 vs 5 cm is within the limit
  EXPECT_EQ(r.metrics.num_dbh_pairs, 0);
  EXPECT_TRUE(std::isnan(r.metrics.dbh_rmse_cm));

  o = InventoryMatchOptions();
  o.dbh_from_ok_only = true;  // E3 (partial_arc) leaves the DBH errors, not the detections
  m = MatchInventory(f.estimated, f.truth, o).metrics;
  EXPECT_EQ(m.true_positives, 4);
  EXPECT_EQ(m.num_dbh_pairs, 2);
  EXPECT_NEAR(m.dbh_bias_cm, 0.0, 1e-12);
}

TEST(InventoryMatchTest, OptimalNotGreedy) {
  // X is nearest to A, but giving A to X would leave Y with nothing.
  const std::vector<TruthTree> truth = {Truth(0, 0, 20, kNaN), Truth(1, 0.9, 20, kNaN)};
  const std::vector<EstimatedTree> est = {Estimate(0, 0.4, 0, 20, kNaN), Estimate(1, -0.45, 0, 20, kNaN)};
  const InventoryMatchResult r = MatchInventory(est, truth);
  EXPECT_EQ(r.metrics.true_positives, 2);
  ASSERT_EQ(r.matches.size(), 2u);
  EXPECT_EQ(r.matches[0].estimate_index, 1);
  EXPECT_EQ(r.matches[1].estimate_index, 0);
}

TEST(InventoryMatchTest, NoisyCopyOfAPlotMatchesTreeForTree) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), noise(-0.1, 0.1), dbh(8, 60);
  // A jittered 2 m grid: trees at least 1.4 m apart, so each estimate (within
  // 0.15 m of its tree) has exactly one true partner within 0.5 m.
  std::vector<TruthTree> truth;
  for (int i = 0; i < 2000; ++i) {
    TruthTree t = Truth(i, 2.0 * (i % 50) + jitter(rng), dbh(rng), 20);
    t.y_m = 2.0 * (i / 50) + jitter(rng);
    truth.push_back(t);
  }
  std::vector<EstimatedTree> est;
  for (const auto& t : truth) {
    est.push_back(Estimate(t.tree_id, t.x_m + noise(rng), t.y_m + noise(rng), t.dbh_cm + 0.5, t.height_m));
  }
  std::shuffle(est.begin(), est.end(), rng);
  const InventoryMatchResult r = MatchInventory(est, truth);
  EXPECT_EQ(r.metrics.true_positives, 2000);
  EXPECT_DOUBLE_EQ(r.metrics.f1, 1.0);
  EXPECT_NEAR(r.metrics.dbh_bias_cm, 0.5, 1e-9);
  for (const auto& m : r.matches) {
    EXPECT_EQ(est[m.estimate_index].tree_id, truth[m.truth_index].tree_id);
  }
}

TEST(InventoryMatchTest, EmptyInputsAndBadOptions) {
  const Fixture f;
  InventoryMetrics m = MatchInventory({}, f.truth).metrics;
  EXPECT_DOUBLE_EQ(m.recall, 0.0);
  EXPECT_TRUE(std::isnan(m.precision));
  EXPECT_DOUBLE_EQ(m.f1, 0.0);
  m = MatchInventory({}, {}).metrics;
  EXPECT_TRUE(std::isnan(m.f1));
  InventoryMatchOptions o;
  o.radius_m = 0;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("radius_m"), std::string::npos);
  EXPECT_THROW(MatchInventory(f.estimated, f.truth, o), Error);
}

}  // namespace
}  // namespace forestinv::eval
