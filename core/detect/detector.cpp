#include "core/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/detect/perspective_warp.hpp"
#include "core/detect/sparse_morphology.hpp"

namespace aw {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int MorphShape(KernelShape s) {
  switch (s) {
    case KernelShape::kRect:
      return cv::MORPH_RECT;
    case KernelShape::kCross:
      return cv::MORPH_CROSS;
    case KernelShape::kEllipse:
      break;
  }
  return cv::MORPH_ELLIPSE;
}

// Histogram of the CV_8U values of `image` where `valid` is non-zero; returns their count.
long long MaskedHistogram(const cv::Mat& image, const cv::Mat& valid, int (&hist)[256]) {
  long long total = 0;
  for (int r = 0; r < image.rows; ++r) {
    const uchar* d = image.ptr<uchar>(r);
    const uchar* v = valid.ptr<uchar>(r);
    for (int c = 0; c < image.cols; ++c) {
      if (v[c]) {
        ++hist[d[c]];
        ++total;
      }
    }
  }
  return total;
}

// The smallest rectangle holding every non-zero pixel of a CV_8UC1 image (empty when none).
cv::Rect NonZeroBounds(const cv::Mat& mask) {
  int top = -1, bottom = -1, left = mask.cols, right = -1;
  for (int r = 0; r < mask.rows; ++r) {
    const uchar* m = mask.ptr<uchar>(r);
    int any = 0;
    for (int c = 0; c < mask.cols; ++c) any |= m[c];
    if (!any) continue;
    if (top < 0) top = r;
    bottom = r;
    int c0 = 0, c1 = mask.cols - 1;
    while (!m[c0]) ++c0;
    while (!m[c1]) --c1;
    left = std::min(left, c0);
    right = std::max(right, c1);
  }
  if (top < 0) return {};
  return cv::Rect(left, top, right - left + 1, bottom - top + 1);
}

// The box of component `label` in connectedComponentsWithStats' `stats`, in frame pixels when the
// labelled image starts `offset` px into the frame.
cv::Rect ComponentBox(const cv::Mat& stats, int label, cv::Point offset) {
  return cv::Rect(stats.at<int>(label, cv::CC_STAT_LEFT) + offset.x,
                  stats.at<int>(label, cv::CC_STAT_TOP) + offset.y,
                  stats.at<int>(label, cv::CC_STAT_WIDTH),
                  stats.at<int>(label, cv::CC_STAT_HEIGHT));
}

// A component's centroid in whole-frame coordinates from its centroid in a region starting
// `offset` px in: OpenCV's value (integer coordinate sum / area) for the whole frame, exactly.
double ShiftedCentroid(double centroid_in_roi, int area, int offset) {
  const long long sum = std::llround(centroid_in_roi * area);
  return static_cast<double>(sum + static_cast<long long>(offset) * area) / area;
}

// What dilation starts from, given `eroded` (the erosion of `raw`): the eroded pixels, or with
// erode_reconstruct each component of raw holding one restored whole (into *out, raw's size).
const cv::Mat& KeptComponents(const cv::Mat& eroded, const cv::Mat& raw, const DetectParams& params,
                              cv::Mat* out, SparseMorphologyScratch* scratch) {
  if (!params.erode_reconstruct) return eroded;
  Reconstruct(eroded, raw, out, scratch);
  return *out;
}

// The measured edge allowance: scale x the median of |difference| / edge strength over the
// valid pixels (every second row and column) with an edge strength of at least 16 grey levels,
// at least `floor`; `floor` when there are fewer than 50 such pixels.
double MeasuredEdgeAllowance(const cv::Mat& plain_diff, const cv::Mat& edge, const cv::Mat& valid,
                             double scale, double floor) {
  constexpr int kMinEdge = 16;
  constexpr int kBinsPerUnit = 128;  // ratio resolution 1/128, up to 255/128
  int hist[256] = {0};
  long long n = 0;
  for (int r = 0; r < edge.rows; r += 2) {
    const uchar* d = plain_diff.ptr<uchar>(r);
    const uchar* e = edge.ptr<uchar>(r);
    const uchar* v = valid.ptr<uchar>(r);
    for (int c = 0; c < edge.cols; c += 2)
      if (v[c] && e[c] >= kMinEdge) {
        ++hist[std::min(255, d[c] * kBinsPerUnit / e[c])];
        ++n;
      }
  }
  if (n < 50) return floor;
  return std::max(floor, scale * HistogramQuantileInterpolated(hist, n, 0.5) / kBinsPerUnit);
}

}  // namespace

int MaskedMedian(const cv::Mat& image, const cv::Mat& valid) {
  int hist[256] = {0};
  const long long total = MaskedHistogram(image, valid, hist);
  if (total == 0) return -1;
  long long acc = 0;
  for (int i = 0; i < 256; ++i) {
    acc += hist[i];
    if (2 * acc >= total) return i;
  }
  return 255;
}

double MaskedMedianInterpolated(const cv::Mat& image, const cv::Mat& valid) {
  return MaskedQuantileInterpolated(image, valid, 0.5, nullptr);
}

double HalfNormalQuantile(double q) {
  // Solves erf(z / sqrt(2)) = q by bisection (q in (0, 1)).
  double lo = 0, hi = 10;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::sqrt(2.0)) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double MaskedQuantileInterpolated(const cv::Mat& image, const cv::Mat& valid, double q,
                                  long long* count) {
  int hist[256] = {0};
  const long long total = MaskedHistogram(image, valid, hist);
  if (count) *count = total;
  return HistogramQuantileInterpolated(hist, total, q);
}

void Detector::Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray,
                   const HomographyResult& homography, const DetectParams& params,
                   DetectionFrame* out, StageTimings* timings) {
  BaselineFrame base;
  if (homography.ok) {
    base.gray = prev_gray;
    base.curr_from_base = homography.curr_from_prev;
    base.frames = 1;
  }
  Run(curr_gray, base, params, out, timings);
}

void Detector::Run(const cv::Mat& curr_gray, const BaselineFrame& base, const DetectParams& given,
                   DetectionFrame* out, StageTimings* timings) {
  // This frame's parameters: `given`, but eroded when its measured edge allowance is above
  // detect.edge_allowance_erode_above (below).
  DetectParams params = given;
  *out = DetectionFrame{};
  if (timings) {
    timings->warp_ms = timings->difference_ms = timings->threshold_ms = 0;
    timings->morphology_ms = timings->blobs_ms = 0;
  }
  if (!base.usable() || curr_gray.empty() || base.gray.size() != curr_gray.size()) return;
  const cv::Size size = curr_gray.size();
  // Warp and |difference| (eq. 6).
  DifferenceImages images;
  differencer_.Run(base.gray, curr_gray, base.curr_from_base, params, &pool_, &images, timings);
  out->gain = images.gain.gain;
  out->offset = images.gain.offset;
  if (!base.low_texture.empty()) {
    // Homography fallback: only the smooth part of the frame (BaselineFrame::low_texture). The
    // noise estimate is taken there too (the differencer's histogram covered the whole frame).
    cv::bitwise_and(images.valid, base.low_texture, images.valid);
    cv::bitwise_and(images.diff, base.low_texture, images.diff);
    images.plain_hist = nullptr;
  }
  const cv::Mat& valid = images.valid;
  const cv::Mat& diff = images.diff;
  const cv::Mat& plain_diff = images.plain_diff;

  // Threshold.
  auto t0 = std::chrono::steady_clock::now();
  const bool adaptive = params.threshold_mode == ThresholdMode::kAdaptive;
  // sigma = (the noise_quantile of |d|) / (that quantile of |N(0, 1)|): 1.4826 x MAD at 0.5.
  const double z = HalfNormalQuantile(params.noise_quantile);
  const auto adaptive_threshold = [&](double quantile) {
    return std::max(params.adaptive_min_threshold, params.adaptive_k * quantile / z);
  };
  double thr = params.threshold;
  double global_median = 0;
  if (adaptive) {
    // After compensation the signed difference has median ~0, so its MAD is median(|d|).
    // The noise level comes from the plain difference (the tolerant one is mostly 0).
    // The differencer's histogram of plain_diff inside valid, when it made one.
    global_median = std::max(
        0.0, images.plain_hist
                 ? HistogramQuantileInterpolated(images.plain_hist, images.plain_count,
                                                 params.noise_quantile)
                 : MaskedQuantileInterpolated(plain_diff, valid, params.noise_quantile, nullptr));
    out->noise_sigma = global_median / z;
    thr = adaptive_threshold(global_median);
  }
  out->threshold_used = thr;
  cv::Mat mask_raw = pool_.Acquire(size, CV_8UC1);
  if (params.edge_allowance > 0 && base.low_texture.empty()) {
    // The threshold at each pixel: thr + allowance x edge strength (the smaller of the two
    // frames' 3x3 grey range), instead of one threshold for all.
    // Not on a homography-fallback frame: it differences the smooth sky only, whose few edges
    // are mostly a target's own, so the allowance would only raise the target's bar.
    if (edge_kernel_.empty()) edge_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
    cv::morphologyEx(curr_gray, edge_curr_, cv::MORPH_GRADIENT, edge_kernel_);
    cv::morphologyEx(differencer_.warped(), edge_prev_, cv::MORPH_GRADIENT, edge_kernel_);
    cv::min(edge_curr_, edge_prev_, edge_curr_);
    const double allowance =
        params.edge_allowance_scale > 0
            ? MeasuredEdgeAllowance(plain_diff, edge_curr_, valid, params.edge_allowance_scale,
                                    params.edge_allowance)
            : params.edge_allowance;
    out->edge_allowance_used = allowance;
    if (params.edge_allowance_erode_above > 0 && allowance > params.edge_allowance_erode_above &&
        params.erode_iterations == 0) {
      params.erode_iterations = 1;
      out->edge_eroded = true;
    }
    // Integer differences: d > thr + a e exactly when d > floor(thr + a e), one table entry per
    // edge strength (255: never).
    edge_lut_.create(1, 256, CV_8U);
    for (int e = 0; e < 256; ++e)
      edge_lut_.at<uchar>(e) = cv::saturate_cast<uchar>(std::floor(thr + allowance * e));
    cv::LUT(edge_curr_, edge_lut_, edge_prev_);  // edge_prev_ now holds the per-pixel threshold
    cv::compare(diff, edge_prev_, mask_raw, cv::CMP_GT);
  } else {
    cv::threshold(diff, mask_raw, thr, 255, cv::THRESH_BINARY);
  }
  if (timings) timings->threshold_ms = MsSince(t0);

  // Morphology.
  t0 = std::chrono::steady_clock::now();
  const int shape = MorphShape(params.kernel_shape);
  if (kernel_key_[0] != shape || kernel_key_[1] != params.erode_size_px ||
      kernel_key_[2] != params.dilate_size_px) {
    kernel_erode_ =
        cv::getStructuringElement(shape, cv::Size(params.erode_size_px, params.erode_size_px));
    kernel_dilate_ =
        cv::getStructuringElement(shape, cv::Size(params.dilate_size_px, params.dilate_size_px));
    kernel_key_[0] = shape;
    kernel_key_[1] = params.erode_size_px;
    kernel_key_[2] = params.dilate_size_px;
  }
  cv::Mat mask = pool_.Acquire(size, CV_8UC1);
  const cv::Mat* eroded = &mask_raw;
  // cv::erode / cv::dilate (constant 0 border) computed only near the mask's set pixels.
  if (params.erode_iterations > 0) {
    SparseMorphology(cv::MORPH_ERODE, mask_raw, kernel_erode_, params.erode_iterations, &tmp_,
                     &morph_scratch_);
    eroded = &KeptComponents(tmp_, mask_raw, params, &recon_, &morph_scratch_);
  }
  if (params.dilate_iterations > 0)
    SparseMorphology(cv::MORPH_DILATE, *eroded, kernel_dilate_, params.dilate_iterations, &mask,
                     &morph_scratch_);
  else
    eroded->copyTo(mask);
  if (timings) timings->morphology_ms = MsSince(t0);

  // Blobs.
  t0 = std::chrono::steady_clock::now();
  // Labelling only the bounding box of the mask's set pixels, its corner on even coordinates
  // (OpenCV labels 2 x 2 blocks in scan order, so the label numbering, the stats and with them
  // the detections' order stay those of the whole frame).
  const cv::Rect set_box = NonZeroBounds(mask);
  int n = 1;
  cv::Rect roi;
  if (!set_box.empty()) {
    roi = cv::Rect(set_box.x & ~1, set_box.y & ~1, 0, 0);
    roi.width = set_box.br().x - roi.x;
    roi.height = set_box.br().y - roi.y;
    n = cv::connectedComponentsWithStats(mask(roi), labels_, stats_, centroids_, 8, CV_32S);
  }
  // A component of `labels` (its `label`, `box` in frame pixels, the labels image starting at
  // `offset` in the frame, its stats) becomes a detection when it passes the size filters.
  std::vector<Detection>* sink = &out->detections;
  const auto emit = [&](const cv::Mat& labels, int label, const cv::Rect& box, cv::Point offset,
                        int area, double cx, double cy) {
    if (area < params.min_area_px || area > params.max_area_px) return;
    double sum = 0;
    int raw = 0;
    for (int r = box.y; r < box.y + box.height; ++r) {
      const int* l = labels.ptr<int>(r - offset.y);
      const uchar* d = diff.ptr<uchar>(r);
      const uchar* m = mask_raw.ptr<uchar>(r);
      for (int c = box.x; c < box.x + box.width; ++c)
        if (l[c - offset.x] == label) {
          sum += d[c];
          if (m[c]) ++raw;
        }
    }
    if (raw < params.min_raw_px) return;
    Detection det;
    det.bbox_px = cv::Rect2d(box);
    det.area_px = area;
    det.centroid_px =
        cv::Point2d(ShiftedCentroid(cx, area, offset.x), ShiftedCentroid(cy, area, offset.y));
    det.mean_diff = sum / area;
    sink->push_back(det);
  };
  for (int label = 1; label < n; ++label)
    emit(labels_, label, ComponentBox(stats_, label, roi.tl()), roi.tl(),
         stats_.at<int>(label, cv::CC_STAT_AREA), centroids_.at<double>(label, 0),
         centroids_.at<double>(label, 1));
  if (params.weak_seed_ratio > 0 && params.erode_iterations > 0) {
    // Weak candidates: the components of mask_raw holding a seed above ratio x threshold
    // that erosion did not keep, dilated and labelled as the kept ones.
    cv::threshold(diff, weak_seed_, params.weak_seed_ratio * thr, 255, cv::THRESH_BINARY);
    cv::subtract(weak_seed_, *eroded, weak_seed_);
    Reconstruct(weak_seed_, mask_raw, &weak_recon_, &morph_scratch_);
    cv::subtract(weak_recon_, *eroded, weak_recon_);
    if (params.dilate_iterations > 0)
      SparseMorphology(cv::MORPH_DILATE, weak_recon_, kernel_dilate_, params.dilate_iterations,
                       &weak_mask_, &morph_scratch_);
    else
      weak_recon_.copyTo(weak_mask_);
    const cv::Rect weak_box = NonZeroBounds(weak_mask_);
    if (!weak_box.empty()) {
      const int nw = cv::connectedComponentsWithStats(weak_mask_(weak_box), labels_, stats_,
                                                      centroids_, 8, CV_32S);
      sink = &out->weak_detections;
      for (int label = 1; label < nw; ++label)
        emit(labels_, label, ComponentBox(stats_, label, weak_box.tl()), weak_box.tl(),
             stats_.at<int>(label, cv::CC_STAT_AREA), centroids_.at<double>(label, 0),
             centroids_.at<double>(label, 1));
    }
  }
  if (timings) timings->blobs_ms = MsSince(t0);

  out->diff = diff;
  out->valid = valid;
  out->mask_raw = mask_raw;
  out->mask = mask;
  out->ran = true;
}

}  // namespace aw
