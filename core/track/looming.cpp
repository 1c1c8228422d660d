#include "core/track/looming.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aw {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

}  // namespace

RobustLine FitTheilSen(const std::vector<double>& t, const std::vector<double>& y) {
  RobustLine line;
  const size_t n = std::min(t.size(), y.size());
  line.n = static_cast<int>(n);
  if (n < 2) return line;
  std::vector<double> slopes;
  slopes.reserve(n * (n - 1) / 2);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (std::abs(t[j] - t[i]) > 1e-12) slopes.push_back((y[j] - y[i]) / (t[j] - t[i]));
  if (slopes.empty()) return line;
  line.slope = Median(slopes);
  std::vector<double> r(n);
  for (size_t i = 0; i < n; ++i) r[i] = y[i] - line.slope * t[i];
  line.intercept = Median(r);
  double tm = 0;
  for (size_t i = 0; i < n; ++i) tm += t[i];
  tm /= static_cast<double>(n);
  double stt = 0;
  for (size_t i = 0; i < n; ++i) {
    stt += (t[i] - tm) * (t[i] - tm);
    r[i] = std::abs(y[i] - line.intercept - line.slope * t[i]);
  }
  const double sigma = 1.4826 * Median(r);
  line.slope_sigma = stt > 0 ? sigma / std::sqrt(stt) : std::numeric_limits<double>::infinity();
  line.ok = true;
  return line;
}

LoomingEstimate EstimateLooming(const std::vector<double>& time_s,
                                const std::vector<double>& size_px,
                                const std::vector<double>& cx_px, const std::vector<double>& cy_px,
                                int min_frames, double min_log_size_sigma) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LoomingEstimate e;
  e.ttc_s = e.ttc_sigma_s = e.bearing_rate_px_s = nan;
  if (static_cast<int>(time_s.size()) < min_frames || time_s.size() < 2) return e;
  std::vector<double> logs(size_px.size());
  for (size_t i = 0; i < size_px.size(); ++i) logs[i] = std::log(std::max(size_px[i], 1e-3));
  const RobustLine g = FitTheilSen(time_s, logs);
  if (!g.ok) return e;
  e.ok = true;
  e.growth_per_s = g.slope;
  e.growth_sigma_per_s = g.slope_sigma;
  if (min_log_size_sigma > 0) {
    double tm = 0, stt = 0;
    for (double t : time_s) tm += t;
    tm /= static_cast<double>(time_s.size());
    for (double t : time_s) stt += (t - tm) * (t - tm);
    if (stt > 0)
      e.growth_sigma_per_s = std::max(e.growth_sigma_per_s, min_log_size_sigma / std::sqrt(stt));
  }
  if (g.slope > 0) {
    e.ttc_s = 1.0 / g.slope;
    e.ttc_sigma_s = g.slope_sigma / (g.slope * g.slope);
  }
  const RobustLine bx = FitTheilSen(time_s, cx_px);
  const RobustLine by = FitTheilSen(time_s, cy_px);
  if (bx.ok && by.ok) e.bearing_rate_px_s = std::hypot(bx.slope, by.slope);
  return e;
}

}  // namespace aw
