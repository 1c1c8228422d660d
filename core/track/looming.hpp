// Looming: time to collision from the growth of an object's apparent size, and its bearing
// rate, by robust line fits over a sliding window.
#pragma once

#include <vector>

namespace aw {

// Theil-Sen line y = a + b t: b the median of all pairwise slopes, a the median of y - b t.
// sigma_b is a robust standard error: 1.4826 MAD(residuals) / sqrt(sum (t - mean t)^2).
struct RobustLine {
  double intercept = 0;
  double slope = 0;
  double slope_sigma = 0;
  int n = 0;
  bool ok = false;  // n >= 2 and the times are not all equal
};
RobustLine FitTheilSen(const std::vector<double>& t, const std::vector<double>& y);

struct LoomingEstimate {
  bool ok = false;          // enough samples for a fit
  double growth_per_s = 0;  // d log(size) / dt (1/s)
  double growth_sigma_per_s = 0;
  // τ = size / (d size/dt) = 1 / growth (s); NaN unless growth > 0.
  double ttc_s = 0;
  double ttc_sigma_s = 0;  // first-order: sigma_growth / growth^2 (s); NaN when ttc_s is NaN
  // Camera-compensated centre drift, px/s (NaN when not ok).
  double bearing_rate_px_s = 0;
};

// time_s, size_px (> 0: linear size, e.g. sqrt(w h)) and the centres (all in the CURRENT
// frame's pixels, i.e. already carried through every later homography) of the detections in
// the window; min_frames as LoomingParams. min_log_size_sigma (LoomingParams): floor of the
// per-sample log-size noise in the growth's standard error, so a handful of samples that
// happen to lie on a line (robust residual scale near 0) do not give an enormous z.
LoomingEstimate EstimateLooming(const std::vector<double>& time_s,
                                const std::vector<double>& size_px,
                                const std::vector<double>& cx_px, const std::vector<double>& cy_px,
                                int min_frames, double min_log_size_sigma = 0.0);

}  // namespace aw
