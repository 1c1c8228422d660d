// Summary statistics of a stream of durations in O(1) memory (a fixed histogram, no samples):
// the report's per-stage timings over clips of any length.
#pragma once

#include <array>
#include <cstdint>

namespace aw {

// Count, mean and max are exact. Quantile(q) is the sample of rank min(n-1, floor(q*n)) in
// sorted order (the rule of sorting every sample), taken from a log-spaced histogram of
// kBinsPerDecade bins per decade over [kMinMs, kMaxMs): the value returned lies in the same
// bin as the exact one, so within a factor 10^(1/kBinsPerDecade) (4.7 %) of it, and never
// outside the observed [min, max]; the first and last
// ranks are the exact min and max. Values below kMinMs (zeros: a stage that did not run) and
// above kMaxMs have a bin each, reported as the observed min and max. ~3.2 KiB per instance.
class DurationStats {
 public:
  static constexpr int kBinsPerDecade = 50;
  static constexpr double kMinMs = 1e-3;
  static constexpr double kMaxMs = 1e5;
  static constexpr int kDecades = 8;  // log10(kMaxMs / kMinMs)

  void Add(double ms);
  long long count() const { return count_; }
  double mean_ms() const;           // NaN when empty
  double min_ms() const;            // NaN when empty
  double max_ms() const;            // NaN when empty
  double Quantile(double q) const;  // NaN when empty

 private:
  static constexpr int kBins = kDecades * kBinsPerDecade + 2;  // + below, above
  std::array<std::uint32_t, kBins> bins_{};
  long long count_ = 0;
  double sum_ = 0, min_ = 0, max_ = 0;
};

}  // namespace aw
