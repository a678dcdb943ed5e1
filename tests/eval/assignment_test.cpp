#include "forestinv/eval/assignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Best {
  int matched = 0;
  double cost = 0;
};

// Every partial matching, ranked by (most pairs, least cost).
void BruteForce(const Eigen::MatrixXd& c, double max_cost, int row, std::vector<char>& used, int matched,
                double cost, Best* best) {
  if (row == c.rows()) {
    if (matched > best->matched || (matched == best->matched && cost < best->cost)) *best = {matched, cost};
    return;
  }
  BruteForce(c, max_cost, row + 1, used, matched, cost, best);
  for (int col = 0; col < c.cols(); ++col) {
    if (used[col] || !std::isfinite(c(row, col)) || c(row, col) > max_cost) continue;
    used[col] = 1;
    BruteForce(c, max_cost, row + 1, used, matched + 1, cost + c(row, col), best);
    used[col] = 0;
  }
}

// The pairs are one-to-one, allowed, and add up to the reported totals.
void ExpectConsistent(const Eigen::MatrixXd& c, double max_cost, const Assignment& a) {
  ASSERT_EQ(a.col_of_row.size(), static_cast<size_t>(c.rows()));
  ASSERT_EQ(a.row_of_col.size(), static_cast<size_t>(c.cols()));
  int matched = 0;
  double cost = 0;
  for (int r = 0; r < c.rows(); ++r) {
    const int col = a.col_of_row[r];
    if (col < 0) {
      continue;
    }
    ASSERT_LT(col, c.cols());
    EXPECT_EQ(a.row_of_col[col], r);
    EXPECT_TRUE(std::isfinite(c(r, col)) && c(r, col) <= max_cost) << r << "," << col;
    ++matched;
    cost += c(r, col);
  }
  for (int col = 0; col < c.cols(); ++col) {
    if (a.row_of_col[col] >= 0) {
      EXPECT_EQ(a.col_of_row[a.row_of_col[col]], col);
    }
  }
  EXPECT_EQ(a.num_matched, matched);
  EXPECT_NEAR(a.total_cost, cost, 1e-9);
}

TEST(AssignmentTest, BeatsGreedyOnAHandCheckedMatrix) {
  // Greedy takes (0,0)=1 and then must pay 9 + 9; the optimum is 2 + 2 + 3 = 7.
  Eigen::MatrixXd c(3, 3);
  c << 1, 2, 9,  //
      2, 9, 9,   //
      9, 9, 3;
  const Assignment a = SolveAssignment(c);
  ExpectConsistent(c, 1e9, a);
  EXPECT_EQ(a.num_matched, 3);
  EXPECT_DOUBLE_EQ(a.total_cost, 7);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{1, 0, 2}));
}

TEST(AssignmentTest, MoreMatchesBeatLowerCost) {
  // Row 0 alone could take column 0 at 0.1, but then row 1 has nothing:
  // two pairs at 0.4 + 0.4 are preferred to one at 0.1.
  Eigen::MatrixXd c(2, 2);
  c << 0.1, 0.4,  //
      0.4, kNaN;
  const Assignment a = SolveAssignment(c, 0.5);
  EXPECT_EQ(a.num_matched, 2);
  EXPECT_NEAR(a.total_cost, 0.8, 1e-12);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{1, 0}));
  // Over the radius a pair is forbidden even though its cost is finite.
  const Assignment tight = SolveAssignment(c, 0.3);
  EXPECT_EQ(tight.num_matched, 1);
  EXPECT_EQ(tight.col_of_row, (std::vector<int>{0, -1}));
}

TEST(AssignmentTest, EmptyAndAllForbidden) {
  EXPECT_EQ(SolveAssignment(Eigen::MatrixXd(0, 4)).row_of_col, std::vector<int>(4, -1));
  const Assignment a = SolveAssignment(Eigen::MatrixXd::Constant(2, 3, 5.0), 1.0);
  EXPECT_EQ(a.num_matched, 0);
  EXPECT_EQ(a.col_of_row, std::vector<int>(2, -1));
}

TEST(AssignmentTest, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> cost(-1.0, 3.0);
  std::uniform_int_distribution<int> size(1, 6);
  std::bernoulli_distribution forbid(0.35), nan(0.1);
  for (int trial = 0; trial < 400; ++trial) {
    const int rows = size(rng), cols = size(rng);
    Eigen::MatrixXd c(rows, cols);
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) {
        c(r, k) = nan(rng) ? kNaN : cost(rng);
      }
    }
    const double max_cost = forbid(rng) ? 1.0 : 3.0;
    Best best;
    std::vector<char> used(cols, 0);
    BruteForce(c, max_cost, 0, used, 0, 0.0, &best);
    const Assignment a = SolveAssignment(c, max_cost);
    ExpectConsistent(c, max_cost, a);
    EXPECT_EQ(a.num_matched, best.matched) << "trial " << trial << "\n" << c;
    EXPECT_NEAR(a.total_cost, best.cost, 1e-9) << "trial " << trial << "\n" << c;
  }
}

TEST(AssignmentTest, SparseAgreesWithDenseOnRandomGraphs) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cost(0.0, 1.0);
  std::bernoulli_distribution keep(0.08);
  for (int trial = 0; trial < 50; ++trial) {
    const int rows = 30, cols = 24;
    Eigen::MatrixXd dense = Eigen::MatrixXd::Constant(rows, cols, kNaN);
    std::vector<AssignmentEdge> edges;
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) {
        if (!keep(rng)) {
          continue;
        }
        dense(r, k) = cost(rng);
        edges.push_back({r, k, dense(r, k)});
      }
    }
    // A duplicate with a higher cost must not replace the original.
    if (!edges.empty()) {
      edges.push_back({edges[0].row, edges[0].col, edges[0].cost + 5});
    }
    const Assignment s = SolveSparseAssignment(rows, cols, edges);
    const Assignment d = SolveAssignment(dense);
    ExpectConsistent(dense, 1.0, s);
    EXPECT_EQ(s.num_matched, d.num_matched);
    EXPECT_NEAR(s.total_cost, d.total_cost, 1e-9);
  }
}

TEST(AssignmentTest, SparseRejectsOutOfRangePairs) {
  EXPECT_THROW(SolveSparseAssignment(2, 2, {{0, 2, 0.1}}), Error);
  EXPECT_EQ(SolveSparseAssignment(2, 3, {}).num_matched, 0);
}

}  // namespace
}  // namespace forestinv::eval
