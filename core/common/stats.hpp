// Small order statistics shared by the tracker and the benchmark.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace aw {

// The median of v (the mean of the two middle values for an even count); 0 when v is empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

}  // namespace aw
