#include "core/track/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aw {
namespace {

// Rows <= cols. Classic potential-based Hungarian with 1-based padding; a[i][j] finite.
std::vector<int> SolveRowsLeCols(int n, int m, const std::vector<double>& a) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<size_t>(n) + 1, 0.0), v(static_cast<size_t>(m) + 1, 0.0);
  std::vector<int> p(static_cast<size_t>(m) + 1, 0), way(static_cast<size_t>(m) + 1, 0);
  auto cost = [&](int i, int j) { return a[static_cast<size_t>(i - 1) * m + (j - 1)]; };
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<size_t>(m) + 1, inf);
    std::vector<char> used(static_cast<size_t>(m) + 1, 0);
    do {
      used[static_cast<size_t>(j0)] = 1;
      const int i0 = p[static_cast<size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) continue;
        const double cur = cost(i0, j) - u[static_cast<size_t>(i0)] - v[static_cast<size_t>(j)];
        if (cur < minv[static_cast<size_t>(j)]) {
          minv[static_cast<size_t>(j)] = cur;
          way[static_cast<size_t>(j)] = j0;
        }
        if (minv[static_cast<size_t>(j)] < delta) {
          delta = minv[static_cast<size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) {
          u[static_cast<size_t>(p[static_cast<size_t>(j)])] += delta;
          v[static_cast<size_t>(j)] -= delta;
        } else {
          minv[static_cast<size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<size_t>(j0)];
      p[static_cast<size_t>(j0)] = p[static_cast<size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(static_cast<size_t>(n), -1);
  for (int j = 1; j <= m; ++j)
    if (p[static_cast<size_t>(j)] != 0)
      row_to_col[static_cast<size_t>(p[static_cast<size_t>(j)] - 1)] = j - 1;
  return row_to_col;
}

}  // namespace

std::vector<int> SolveAssignment(const CostMatrix& m) {
  std::vector<int> result(static_cast<size_t>(m.rows), -1);
  if (m.rows == 0 || m.cols == 0) return result;
  // Forbidden pairs get a cost larger than any sum of allowed costs, so the solver first
  // maximises the number of allowed pairs; they are dropped afterwards.
  double max_allowed = 0;
  for (double c : m.cost)
    if (std::isfinite(c) && c < kForbiddenCost) max_allowed = std::max(max_allowed, std::abs(c));
  const double big = (max_allowed + 1.0) * (std::max(m.rows, m.cols) + 1) * 2.0;
  const bool transpose = m.rows > m.cols;
  const int n = transpose ? m.cols : m.rows;
  const int k = transpose ? m.rows : m.cols;
  std::vector<double> a(static_cast<size_t>(n) * k);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < k; ++j) {
      const double c = transpose ? m.at(j, i) : m.at(i, j);
      a[static_cast<size_t>(i) * k + j] = (std::isfinite(c) && c < kForbiddenCost) ? c : big;
    }
  }
  const std::vector<int> sol = SolveRowsLeCols(n, k, a);
  for (int i = 0; i < n; ++i) {
    const int j = sol[static_cast<size_t>(i)];
    if (j < 0) continue;
    const int r = transpose ? j : i;
    const int c = transpose ? i : j;
    const double cc = m.at(r, c);
    if (std::isfinite(cc) && cc < kForbiddenCost) result[static_cast<size_t>(r)] = c;
  }
  return result;
}

std::vector<int> GreedyAssignment(std::vector<CostPair> pairs, std::size_t rows, std::size_t cols) {
  std::sort(pairs.begin(), pairs.end(), [](const CostPair& a, const CostPair& b) {
    return a.cost < b.cost ||
           (a.cost == b.cost && (a.row < b.row || (a.row == b.row && a.col < b.col)));
  });
  std::vector<int> row_to_col(rows, -1);
  std::vector<char> col_used(cols, 0);
  for (const CostPair& p : pairs) {
    if (row_to_col[p.row] >= 0 || col_used[p.col]) continue;
    row_to_col[p.row] = static_cast<int>(p.col);
    col_used[p.col] = 1;
  }
  return row_to_col;
}

}  // namespace aw
