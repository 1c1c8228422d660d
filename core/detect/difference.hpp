// The first half of the detection stage (paper §II.C, eq. 6): warp the previous frame onto the
// current one with curr_from_prev, mark where the warped frame is defined, compensate a global
// brightness change and take |difference|. The threshold, morphology and blobs that follow are
// in core/detect/detector.cpp.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/detect_params.hpp"
#include "core/types/frame_result.hpp"
#include "core/types/image_pool.hpp"

namespace aw {

// Pixels this far inside the warped previous frame's outline count as valid (the border of the
// warp, where interpolation mixes in undefined pixels, never makes detections).
inline constexpr int kValidInsetPx = 2;

// Global brightness model current ~= gain x previous + offset, fitted robustly (iteratively
// reweighted least squares with a MAD cut) on a pixel grid inside `valid`.
struct GainOffset {
  double gain = 1.0;
  double offset = 0.0;
};
struct GainFitScratch {
  std::vector<float> x, y, r;  // samples (CollectGainSamples / FitGainOffsetSamples)
  // FitGainOffset's joint histogram of (previous, current) grey levels, index
  // previous x 256 + current (all zero between calls), its non-zero bins, and per-bin residuals.
  std::vector<int> joint;
  std::vector<int> bins;
  std::vector<std::pair<float, int>> residuals;
};
// Fits on a joint histogram of the samples: exactly (bit for bit) the result of
// CollectGainSamples + FitGainOffsetSamples, at a fraction of the cost.
GainOffset FitGainOffset(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                         GainFitScratch* scratch);
// The fit's samples (every 4th row and column, staggered, inside `valid`, neither pixel
// saturated) into scratch->x (previous) and scratch->y (current).
void CollectGainSamples(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                        GainFitScratch* scratch);
// The reference fit on samples already in scratch->x and scratch->y.
GainOffset FitGainOffsetSamples(GainFitScratch* scratch);
// The model as a 256-entry table: table[v] = saturate(gain x v + offset) with OpenCV's own
// rounding (the very conversion once applied to the warped image).
void GainTable(const GainOffset& g, unsigned char table[256]);

// The q-quantile (0 < q < 1) of integer grey levels given as a 256-bin histogram holding
// `total` values, value i taken as uniform over [i - 0.5, i + 0.5) ([0, 0.5) for 0) and the
// quantile interpolated inside its bin; -1 when total is 0.
double HistogramQuantileInterpolated(const int* hist, long long total, double q);

// One row of the difference pass over n pixels (what FrameDifferencer::Run does to each row):
// w[x] = table[w[x]] in place when table is set (256 values in 0..255), pd[x] = |c[x] - w[x]|,
// d[x] = pd[x] & v[x] when d is set (v holds 0 or 255), and ++hist[k * 256 + pd[x]], for some k
// in 0..3, for each x with v[x] != 0 (4 sub-histograms of 256 bins, summed by the caller).
// Returns how many x have v[x] != 0.
int DifferenceRow(const unsigned char* c, unsigned char* w, const unsigned char* v,
                  const int* table, unsigned char* pd, unsigned char* d, int n, int* hist);

// What the difference step hands to the threshold step; all CV_8UC1, current-frame pixels.
struct DifferenceImages {
  cv::Mat valid;       // 255 where the warped previous frame is defined (inset), else 0
  cv::Mat diff;        // the difference the threshold is applied to, 0 outside `valid`
  cv::Mat plain_diff;  // |current - compensated warped previous| everywhere (noise estimate)
  GainOffset gain;     // the brightness model applied (identity when off or not fitted)
  // Histogram of plain_diff over the pixels of `valid` (256 bins, the differencer's buffer,
  // valid until its next Run) and the number of those pixels; null when not computed.
  const int* plain_hist = nullptr;
  long long plain_count = 0;
};

class FrameDifferencer {
 public:
  // prev_gray is the base frame: the previous frame, or frame t-N for a longer baseline with
  // curr_from_prev its chained homography (BaselineFrame). Requires prev_gray and curr_gray
  // CV_8UC1 of one size. `valid` and `diff` come from `pool`
  // (published with the frame's result); `plain_diff` is this object's buffer, overwritten by
  // the next call. Fills timings->warp_ms (the valid region and the warp) and
  // timings->difference_ms (the brightness fit, then one pass: compensation, |difference|,
  // mask and the noise histogram) when timings is set.
  void Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray, const cv::Matx33d& curr_from_prev,
           const DetectParams& params, ImagePool* pool, DifferenceImages* out,
           StageTimings* timings);
  // The warped, brightness-compensated base frame of the last Run (this object's buffer,
  // overwritten by the next call).
  const cv::Mat& warped() const { return warped_; }

 private:
  cv::Mat warped_, plain_diff_;
  GainFitScratch fit_;
  // Per strip, 4 interleaved sub-histograms of 256 bins (DifferenceRow) and its valid count.
  std::vector<std::array<int, 4 * 256>> hist_buf_;
  std::vector<long long> strip_count_;
  std::array<int, 256> hist_{};
  std::array<int, 256> lut32_{};  // the brightness table as 32-bit values (gathered)
};

}  // namespace aw
