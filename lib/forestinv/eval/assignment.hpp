#pragma once
// Optimal one-to-one assignment (the linear assignment problem) on a
// rectangular cost matrix where some pairs are forbidden — the matching step
// behind inventory evaluation (estimated trees ↔ truth trees within a radius).
//
// Objective, in this order: as many matched pairs as possible, then the least
// total cost among those. Counting matches first matters for evaluation: a
// cheaper matching with one pair fewer would turn a true positive into a miss
// and a false alarm.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace forestinv::eval {

struct Assignment {
  std::vector<int> col_of_row;  // matched column of every row, -1 when unmatched
  std::vector<int> row_of_col;  // matched row of every column, -1 when unmatched
  int num_matched = 0;
  double total_cost = 0;  // sum of the matched pairs' costs
};

// cost(r, c) pairs row r with column c. A pair is forbidden when its cost is
// not finite or exceeds max_cost. Shortest-augmenting-path Hungarian method
// with potentials: O(n²·m) for n = min(rows, cols), m = max(rows, cols).
Assignment SolveAssignment(const Eigen::MatrixXd& cost,
                           double max_cost = std::numeric_limits<double>::infinity());

// An allowed pair of a sparse problem; every pair not listed is forbidden.
struct AssignmentEdge {
  int row = 0;
  int col = 0;
  double cost = 0;
};

// The same objective on a sparse problem: the bipartite graph of allowed pairs
// is split into connected components, each solved densely. Matching trees
// within 0.5 m gives components of one to a few trees, so 5000 trees take
// milliseconds where one dense 5000 × 5000 problem would take minutes. A
// repeated pair keeps its lowest cost; throws Error on an index out of range.
Assignment SolveSparseAssignment(int num_rows, int num_cols, const std::vector<AssignmentEdge>& allowed);

}  // namespace forestinv::eval
