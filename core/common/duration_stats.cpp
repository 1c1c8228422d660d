#include "core/common/duration_stats.hpp"

#include <algorithm>
#include <cmath>

namespace aw {

void DurationStats::Add(double ms) {
  if (!std::isfinite(ms)) return;
  int bin = 0;
  if (ms >= kMaxMs) {
    bin = kBins - 1;
  } else if (ms >= kMinMs) {
    const int i = static_cast<int>(std::floor(std::log10(ms / kMinMs) * kBinsPerDecade));
    bin = 1 + std::clamp(i, 0, kDecades * kBinsPerDecade - 1);
  }
  ++bins_[static_cast<size_t>(bin)];
  if (count_ == 0) {
    min_ = max_ = ms;
  } else {
    min_ = std::min(min_, ms);
    max_ = std::max(max_, ms);
  }
  ++count_;
  sum_ += ms;
}

double DurationStats::mean_ms() const {
  return count_ > 0 ? sum_ / static_cast<double>(count_) : std::nan("");
}
double DurationStats::min_ms() const {
  return count_ > 0 ? min_ : std::nan("");
}
double DurationStats::max_ms() const {
  return count_ > 0 ? max_ : std::nan("");
}

double DurationStats::Quantile(double q) const {
  if (count_ == 0) return std::nan("");
  const long long rank = std::min(
      count_ - 1, static_cast<long long>(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  if (rank == 0) return min_;
  if (rank == count_ - 1) return max_;
  long long seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<size_t>(b)];
    if (seen <= rank) continue;
    if (b == 0) return min_;
    if (b == kBins - 1) return max_;
    // The bin's geometric centre, kept within what was observed.
    const double centre = kMinMs * std::pow(10.0, (b - 1 + 0.5) / kBinsPerDecade);
    return std::clamp(centre, min_, max_);
  }
  return max_;
}

}  // namespace aw
