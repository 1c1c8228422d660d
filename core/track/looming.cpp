#include "core/track/looming.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/stats.hpp"

namespace aw {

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

namespace {

// Fills τ, its std and the bearing rate from a growth estimate.
// No estimate yet: time to collision, its sigma and the bearing rate unknown (NaN).
LoomingEstimate UnknownLooming() {
  LoomingEstimate e;
  e.ttc_s = e.ttc_sigma_s = e.bearing_rate_px_s = std::numeric_limits<double>::quiet_NaN();
  return e;
}

// A line's slope std floored at the std that a per-sample noise of floor_sigma (y units) gives
// over the first n times: max(slope_sigma, floor_sigma / sqrt(sum (t - mean t)^2)). No floor
// when floor_sigma <= 0 or the times are all equal.
double FlooredSlopeSigma(double slope_sigma, const std::vector<double>& time_s, size_t n,
                         double floor_sigma) {
  if (!(floor_sigma > 0) || n == 0) return slope_sigma;
  double tm = 0, stt = 0;
  for (size_t i = 0; i < n; ++i) tm += time_s[i];
  tm /= static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) stt += (time_s[i] - tm) * (time_s[i] - tm);
  return stt > 0 ? std::max(slope_sigma, floor_sigma / std::sqrt(stt)) : slope_sigma;
}

std::vector<double> LogSizes(const std::vector<double>& size_px) {
  std::vector<double> logs(size_px.size());
  for (size_t i = 0; i < size_px.size(); ++i) logs[i] = std::log(std::max(size_px[i], 1e-3));
  return logs;
}

void Finish(double g, double g_sigma, const std::vector<double>& time_s,
            const std::vector<double>& cx_px, const std::vector<double>& cy_px,
            LoomingEstimate* e) {
  e->ok = true;
  e->growth_per_s = g;
  e->growth_sigma_per_s = g_sigma;
  if (g > 0) {
    e->ttc_s = 1.0 / g;
    e->ttc_sigma_s = g_sigma / (g * g);
  }
  const RobustLine bx = FitTheilSen(time_s, cx_px);
  const RobustLine by = FitTheilSen(time_s, cy_px);
  if (bx.ok && by.ok) e->bearing_rate_px_s = std::hypot(bx.slope, by.slope);
}

}  // namespace

RobustLine FitWeightedHuber(const std::vector<double>& t, const std::vector<double>& y,
                            const std::vector<double>& sigma) {
  RobustLine line;
  const size_t n = std::min({t.size(), y.size(), sigma.size()});
  line.n = static_cast<int>(n);
  if (n < 2) return line;
  std::vector<double> w0(n), h(n, 1.0);
  for (size_t i = 0; i < n; ++i) w0[i] = 1.0 / std::max(sigma[i] * sigma[i], 1e-12);
  double a = 0, b = 0, stt_w = 0;
  constexpr double kHuber = 1.5;
  for (int it = 0; it < 20; ++it) {
    double sw = 0, st = 0, sy = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = w0[i] * h[i];
      sw += w;
      st += w * t[i];
      sy += w * y[i];
    }
    const double tm = st / sw, ym = sy / sw;
    double sty = 0;
    stt_w = 0;
    for (size_t i = 0; i < n; ++i) {
      const double w = w0[i] * h[i];
      stt_w += w * (t[i] - tm) * (t[i] - tm);
      sty += w * (t[i] - tm) * (y[i] - ym);
    }
    if (!(stt_w > 0)) return line;
    const double nb = sty / stt_w, na = ym - nb * tm;
    double change = 0;
    for (size_t i = 0; i < n; ++i) {
      const double z = std::abs(y[i] - na - nb * t[i]) / sigma[i];
      const double nh = z > kHuber ? kHuber / z : 1.0;
      change = std::max(change, std::abs(nh - h[i]));
      h[i] = nh;
    }
    a = na;
    b = nb;
    if (change < 1e-6) break;
  }
  std::vector<double> z(n);
  for (size_t i = 0; i < n; ++i) z[i] = std::abs(y[i] - a - b * t[i]) / sigma[i];
  const double scale = 1.4826 * Median(z);
  line.intercept = a;
  line.slope = b;
  line.slope_sigma = std::max(1.0, scale) / std::sqrt(stt_w);
  line.ok = true;
  return line;
}

double LogSizeSigma(double w_px, double h_px, double meas_size_px, double meas_rel_size,
                    double min_log_size_sigma) {
  const double w = std::max(w_px, 1e-3), h = std::max(h_px, 1e-3);
  const double rw = std::max(meas_size_px, meas_rel_size * w) / w;
  const double rh = std::max(meas_size_px, meas_rel_size * h) / h;
  return std::max(min_log_size_sigma, 0.5 * std::hypot(rw, rh));
}

LoomingEstimate EstimateLoomingWeighted(const std::vector<double>& time_s,
                                        const std::vector<double>& size_px,
                                        const std::vector<double>& log_size_sigma,
                                        const std::vector<double>& cx_px,
                                        const std::vector<double>& cy_px, int min_frames) {
  LoomingEstimate e = UnknownLooming();
  if (static_cast<int>(time_s.size()) < min_frames || time_s.size() < 2) return e;
  const std::vector<double> logs = LogSizes(size_px);
  const RobustLine g = FitWeightedHuber(time_s, logs, log_size_sigma);
  if (!g.ok) return e;
  Finish(g.slope, g.slope_sigma, time_s, cx_px, cy_px, &e);
  return e;
}

LoomingEstimate EstimateLoomingKalman(double w_px, double h_px, double w_rate, double h_rate,
                                      double var_w_rate, double var_h_rate, double cov_wh_rate,
                                      double frame_s, const std::vector<double>& time_s,
                                      const std::vector<double>& cx_px,
                                      const std::vector<double>& cy_px, int min_frames) {
  LoomingEstimate e = UnknownLooming();
  if (static_cast<int>(time_s.size()) < min_frames || !(frame_s > 0) || !(w_px > 0) || !(h_px > 0))
    return e;
  const double k = 0.5 / frame_s;
  const double g = k * (w_rate / w_px + h_rate / h_px);
  const double var =
      k * k *
      (var_w_rate / (w_px * w_px) + var_h_rate / (h_px * h_px) + 2 * cov_wh_rate / (w_px * h_px));
  Finish(g, std::sqrt(std::max(var, 0.0)), time_s, cx_px, cy_px, &e);
  return e;
}

LoomingEstimate EstimateLoomingInverse(const std::vector<double>& time_s,
                                       const std::vector<double>& size_px,
                                       const std::vector<double>& cx_px,
                                       const std::vector<double>& cy_px, int min_frames,
                                       double min_log_size_sigma) {
  LoomingEstimate e = UnknownLooming();
  const size_t n = std::min(time_s.size(), size_px.size());
  if (static_cast<int>(n) < min_frames || n < 2) return e;
  std::vector<double> sizes(size_px.begin(), size_px.begin() + static_cast<long>(n));
  for (double& s : sizes) s = std::max(s, 1e-3);
  const double m = Median(sizes);
  std::vector<double> q(n);
  for (size_t i = 0; i < n; ++i) q[i] = m / sizes[i];
  const RobustLine line = FitTheilSen(time_s, q);
  if (!line.ok) return e;
  const double slope_sigma = FlooredSlopeSigma(line.slope_sigma, time_s, n, min_log_size_sigma);
  const double t_last = *std::max_element(time_s.begin(), time_s.begin() + static_cast<long>(n));
  const double q_last = std::max(line.intercept + line.slope * t_last, 0.05 * Median(q));
  Finish(-line.slope / q_last, slope_sigma / q_last, time_s, cx_px, cy_px, &e);
  return e;
}

LoomingEstimate EstimateLooming(const std::vector<double>& time_s,
                                const std::vector<double>& size_px,
                                const std::vector<double>& cx_px, const std::vector<double>& cy_px,
                                int min_frames, double min_log_size_sigma) {
  LoomingEstimate e = UnknownLooming();
  if (static_cast<int>(time_s.size()) < min_frames || time_s.size() < 2) return e;
  const std::vector<double> logs = LogSizes(size_px);
  const RobustLine g = FitTheilSen(time_s, logs);
  if (!g.ok) return e;
  e.ok = true;
  e.growth_per_s = g.slope;
  e.growth_sigma_per_s =
      FlooredSlopeSigma(g.slope_sigma, time_s, time_s.size(), min_log_size_sigma);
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
