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

// As EstimateLooming with the growth from a Theil-Sen line q = a + b t through the inverse sizes
// q = m / size_px (m the window's median size, so q is about 1): g = -b / q(t_last) at the
// newest sample's time (1/s), its std sigma_b / q(t_last), so g / sigma_g = -b / sigma_b.
// min_log_size_sigma floors sigma_b at min_log_size_sigma / sqrt(sum (t - mean t)^2) (q's
// relative noise equals the size's). When the line has already reached 0 by t_last, q(t_last)
// is taken as 5 % of the window's median q (τ short, not negative).
LoomingEstimate EstimateLoomingInverse(const std::vector<double>& time_s,
                                       const std::vector<double>& size_px,
                                       const std::vector<double>& cx_px,
                                       const std::vector<double>& cy_px, int min_frames,
                                       double min_log_size_sigma = 0.0);

// Weighted robust line y = a + b t with known per-sample stds sigma (> 0): weighted least
// squares, Huber-reweighted (residuals beyond 1.5 sigma down-weighted) until it settles.
// slope_sigma = the model's standard error sqrt(1 / sum w (t - mean_w t)^2), multiplied by the
// residuals' robust scale (1.4826 MAD of r / sigma) when that exceeds 1 (the model never
// claims more precision than its stds give).
RobustLine FitWeightedHuber(const std::vector<double>& t, const std::vector<double>& y,
                            const std::vector<double>& sigma);

// The std of log(sqrt(w h)) for a box of w x h px under the Kalman measurement noise model:
// per side max(meas_size_px, meas_rel_size * side) / side, the two halves added in quadrature,
// floored by min_log_size_sigma (log units).
double LogSizeSigma(double w_px, double h_px, double meas_size_px, double meas_rel_size,
                    double min_log_size_sigma);

// As EstimateLooming with the growth from FitWeightedHuber on log(size_px) with stds
// log_size_sigma (LogSizeSigma per sample).
LoomingEstimate EstimateLoomingWeighted(const std::vector<double>& time_s,
                                        const std::vector<double>& size_px,
                                        const std::vector<double>& log_size_sigma,
                                        const std::vector<double>& cx_px,
                                        const std::vector<double>& cy_px, int min_frames);

// Growth from a Kalman size state: w, h (px), their rates ẇ, ḣ (px/frame) and the 2x2
// covariance of (ẇ, ḣ) (px²/frame²); frame_s the frame interval (s). g = (ẇ/w + ḣ/h) / 2 /
// frame_s, its std by first-order propagation. The bearing rate comes from the window's
// centres as in EstimateLooming; not ok with fewer than min_frames samples.
LoomingEstimate EstimateLoomingKalman(double w_px, double h_px, double w_rate, double h_rate,
                                      double var_w_rate, double var_h_rate, double cov_wh_rate,
                                      double frame_s, const std::vector<double>& time_s,
                                      const std::vector<double>& cx_px,
                                      const std::vector<double>& cy_px, int min_frames);

}  // namespace aw
