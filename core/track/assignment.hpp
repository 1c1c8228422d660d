// Optimal assignment (linear sum assignment) on a rectangular cost matrix.
#pragma once

#include <cstddef>
#include <vector>

namespace aw {

// Row-major cost matrix, rows x cols. Entries >= kForbiddenCost (or non-finite) mark pairs that
// must not be assigned.
struct CostMatrix {
  int rows = 0;
  int cols = 0;
  std::vector<double> cost;  // rows * cols
  double& at(int r, int c) { return cost[static_cast<std::size_t>(r) * cols + c]; }
  double at(int r, int c) const { return cost[static_cast<std::size_t>(r) * cols + c]; }
};

inline constexpr double kForbiddenCost = 1e12;

// Minimum-total-cost one-to-one assignment of rows to columns (shortest augmenting paths with
// potentials, O(n^2 m)). Returns, per row, the assigned column or -1. Among assignments the
// one returned maximises the number of allowed pairs first, then minimises their total cost;
// forbidden pairs are never returned.
std::vector<int> SolveAssignment(const CostMatrix& m);

// One candidate pair of a greedy assignment: row, column and its cost.
struct CostPair {
  double cost = 0;
  std::size_t row = 0, col = 0;
};
// Greedy one-to-one assignment of `rows` rows to `cols` columns: the pairs are taken in
// increasing cost (ties by row, then column), each row and column at most once, so each pair
// taken is the mutual cheapest among what is left. Returns, per row, its column or -1.
std::vector<int> GreedyAssignment(std::vector<CostPair> pairs, std::size_t rows, std::size_t cols);

}  // namespace aw
