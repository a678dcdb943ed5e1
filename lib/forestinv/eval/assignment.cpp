#include "forestinv/eval/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

bool Allowed(double cost, double max_cost) { return std::isfinite(cost) && cost <= max_cost; }

// Minimum-cost assignment of every row of a complete n × m matrix (n ≤ m) to
// a distinct column: Kuhn–Munkres in its shortest-augmenting-path form. Row i
// joins through a Dijkstra-like search over reduced costs c − u − v (never
// negative), then the potentials move by the path length so the matched
// pairs keep zero reduced cost. Returns the column of every row.
std::vector<int> HungarianRowsToColumns(const Eigen::MatrixXd& c) {
  const int n = static_cast<int>(c.rows());
  const int m = static_cast<int>(c.cols());
  const double inf = std::numeric_limits<double>::infinity();
  // Index 0 of the column arrays is a virtual column holding the row being
  // inserted; rows are 1-based in `row_at` so 0 means "free".
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), min_slack(m + 1);
  std::vector<int> row_at(m + 1, 0), came_from(m + 1, 0);
  std::vector<char> in_tree(m + 1);
  for (int i = 1; i <= n; ++i) {
    row_at[0] = i;
    int col = 0;
    std::fill(min_slack.begin(), min_slack.end(), inf);
    std::fill(in_tree.begin(), in_tree.end(), 0);
    do {
      in_tree[col] = 1;
      const int row = row_at[col];
      double delta = inf;
      int next = 0;
      for (int j = 1; j <= m; ++j) {
        if (in_tree[j]) continue;
        const double reduced = c(row - 1, j - 1) - u[row] - v[j];
        if (reduced < min_slack[j]) {
          min_slack[j] = reduced;
          came_from[j] = col;
        }
        if (min_slack[j] < delta) {
          delta = min_slack[j];
          next = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (in_tree[j]) {
          u[row_at[j]] += delta;
          v[j] -= delta;
        } else {
          min_slack[j] -= delta;
        }
      }
      col = next;
    } while (row_at[col] != 0);
    // Flip the alternating path back to the virtual column.
    do {
      const int prev = came_from[col];
      row_at[col] = row_at[prev];
      col = prev;
    } while (col != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_at[j] != 0) col_of_row[row_at[j] - 1] = j - 1;
  }
  return col_of_row;
}

// Disjoint sets over rows [0, R) and columns [R, R + C).
int FindRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Assignment SolveAssignment(const Eigen::MatrixXd& cost, double max_cost) {
  const int rows = static_cast<int>(cost.rows());
  const int cols = static_cast<int>(cost.cols());
  Assignment result;
  result.col_of_row.assign(rows, -1);
  result.row_of_col.assign(cols, -1);
  if (rows == 0 || cols == 0) return result;

  // Forbidden pairs get a cost `forbidden` above any possible difference
  // between the allowed parts of two complete assignments, so one forbidden
  // pair fewer always wins: with allowed costs shifted into [0, range] the
  // allowed part of any assignment lies in [0, n·range]. Shifting every allowed
  // cost by the same amount keeps the order among matchings of one size.
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!Allowed(cost(r, c), max_cost)) continue;
      lowest = std::min(lowest, cost(r, c));
      highest = std::max(highest, cost(r, c));
    }
  }
  if (!std::isfinite(lowest)) return result;  // nothing allowed
  const bool transpose = rows > cols;
  const int n = std::min(rows, cols);
  const double forbidden = 2.0 * (n * (highest - lowest) + 1.0);
  Eigen::MatrixXd shifted(n, std::max(rows, cols));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = Allowed(cost(r, c), max_cost) ? cost(r, c) - lowest : forbidden;
      if (transpose) {
        shifted(c, r) = x;
      } else {
        shifted(r, c) = x;
      }
    }
  }
  const std::vector<int> matched = HungarianRowsToColumns(shifted);
  for (int k = 0; k < n; ++k) {
    const int r = transpose ? matched[k] : k;
    const int c = transpose ? k : matched[k];
    if (r < 0 || c < 0 || !Allowed(cost(r, c), max_cost)) continue;
    result.col_of_row[r] = c;
    result.row_of_col[c] = r;
    ++result.num_matched;
    result.total_cost += cost(r, c);
  }
  return result;
}

Assignment SolveSparseAssignment(int num_rows, int num_cols, const std::vector<AssignmentEdge>& allowed) {
  if (num_rows < 0 || num_cols < 0) throw Error("SolveSparseAssignment: negative problem size");
  Assignment result;
  result.col_of_row.assign(num_rows, -1);
  result.row_of_col.assign(num_cols, -1);
  std::vector<int> parent(static_cast<size_t>(num_rows) + num_cols);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& e : allowed) {
    if (e.row < 0 || e.row >= num_rows || e.col < 0 || e.col >= num_cols) {
      throw Error("SolveSparseAssignment: pair (" + std::to_string(e.row) + ", " + std::to_string(e.col) +
                  ") outside a " + std::to_string(num_rows) + " × " + std::to_string(num_cols) + " problem");
    }
    if (!std::isfinite(e.cost)) continue;
    const int a = FindRoot(parent, e.row);
    const int b = FindRoot(parent, num_rows + e.col);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  // Edges grouped by component root; a component's local indices follow the
  // order its rows and columns first appear.
  std::vector<int> order(allowed.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> root_of_edge(allowed.size());
  for (size_t k = 0; k < allowed.size(); ++k) root_of_edge[k] = FindRoot(parent, allowed[k].row);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return root_of_edge[a] < root_of_edge[b]; });
  std::vector<int> local_row(num_rows, -1), local_col(num_cols, -1);
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin;
    while (end < order.size() && root_of_edge[order[end]] == root_of_edge[order[begin]]) ++end;
    std::vector<int> rows, cols;
    for (size_t k = begin; k < end; ++k) {
      const auto& e = allowed[order[k]];
      if (!std::isfinite(e.cost)) continue;
      if (local_row[e.row] < 0) {
        local_row[e.row] = static_cast<int>(rows.size());
        rows.push_back(e.row);
      }
      if (local_col[e.col] < 0) {
        local_col[e.col] = static_cast<int>(cols.size());
        cols.push_back(e.col);
      }
    }
    Eigen::MatrixXd cost = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(rows.size()),
                                                     static_cast<Eigen::Index>(cols.size()),
                                                     std::numeric_limits<double>::quiet_NaN());
    for (size_t k = begin; k < end; ++k) {
      const auto& e = allowed[order[k]];
      if (!std::isfinite(e.cost)) continue;
      double& cell = cost(local_row[e.row], local_col[e.col]);
      if (std::isnan(cell) || e.cost < cell) cell = e.cost;
    }
    const Assignment part = SolveAssignment(cost);
    for (size_t lr = 0; lr < rows.size(); ++lr) {
      const int lc = part.col_of_row[lr];
      if (lc < 0) continue;
      result.col_of_row[rows[lr]] = cols[lc];
      result.row_of_col[cols[lc]] = rows[lr];
      ++result.num_matched;
      result.total_cost += cost(static_cast<Eigen::Index>(lr), lc);
    }
    for (int r : rows) local_row[r] = -1;
    for (int c : cols) local_col[c] = -1;
    begin = end;
  }
  return result;
}

}  // namespace forestinv::eval
