#include "core/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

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

// A component's centroid in whole-frame coordinates from its centroid in a region starting
// `offset` px in: OpenCV's value (integer coordinate sum / area) for the whole frame, exactly.
double ShiftedCentroid(double centroid_in_roi, int area, int offset) {
  const long long sum = std::llround(centroid_in_roi * area);
  return static_cast<double>(sum + static_cast<long long>(offset) * area) / area;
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

void Detector::Run(const cv::Mat& curr_gray, const BaselineFrame& base, const DetectParams& params,
                   DetectionFrame* out, StageTimings* timings) {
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
  const bool hysteresis = params.hysteresis_ratio < 1.0;
  cv::Mat mask_raw = pool_.Acquire(size, CV_8UC1);
  if (hysteresis) low_.create(size, CV_8UC1);
  const auto threshold_region = [&](const cv::Rect& r, double t) {
    cv::threshold(diff(r), mask_raw(r), t, 255, cv::THRESH_BINARY);
    if (hysteresis)
      cv::threshold(diff(r), low_(r), params.hysteresis_ratio * t, 255, cv::THRESH_BINARY);
  };
  if (adaptive && params.noise_tile_px > 0) {
    // Local noise: each tile is held to its own MAD; a tile with under a quarter of its
    // pixels valid takes the global estimate.
    const int t = params.noise_tile_px;
    for (int y = 0; y < size.height; y += t)
      for (int x = 0; x < size.width; x += t) {
        const cv::Rect r(x, y, std::min(t, size.width - x), std::min(t, size.height - y));
        long long count = 0;
        const double med =
            MaskedQuantileInterpolated(plain_diff(r), valid(r), params.noise_quantile, &count);
        threshold_region(r, adaptive_threshold(4 * count >= r.area() ? med : global_median));
      }
  } else {
    threshold_region(cv::Rect(0, 0, size.width, size.height), thr);
  }
  if (hysteresis) {
    // Keep the components of the low mask that hold at least one seed.
    const int nl = cv::connectedComponents(low_, hyst_labels_, 8, CV_32S);
    keep_.assign(static_cast<size_t>(nl), 0);
    for (int r = 0; r < size.height; ++r) {
      const uchar* m = mask_raw.ptr<uchar>(r);
      const int* l = hyst_labels_.ptr<int>(r);
      for (int c = 0; c < size.width; ++c)
        if (m[c]) keep_[static_cast<size_t>(l[c])] = 1;
    }
    keep_[0] = 0;
    for (int r = 0; r < size.height; ++r) {
      uchar* m = mask_raw.ptr<uchar>(r);
      const int* l = hyst_labels_.ptr<int>(r);
      for (int c = 0; c < size.width; ++c) m[c] = keep_[static_cast<size_t>(l[c])] ? 255 : 0;
    }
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
  const cv::Mat& eroded = params.erode_iterations > 0 ? tmp_ : mask_raw;
  if (params.erode_iterations > 0)
    cv::erode(mask_raw, tmp_, kernel_erode_, cv::Point(-1, -1), params.erode_iterations,
              cv::BORDER_CONSTANT, cv::Scalar(0));
  if (params.dilate_iterations > 0)
    cv::dilate(eroded, mask, kernel_dilate_, cv::Point(-1, -1), params.dilate_iterations,
               cv::BORDER_CONSTANT, cv::Scalar(0));
  else
    eroded.copyTo(mask);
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
  for (int label = 1; label < n; ++label) {
    const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
    if (area < params.min_area_px || area > params.max_area_px) continue;
    const cv::Rect box(stats_.at<int>(label, cv::CC_STAT_LEFT) + roi.x,
                       stats_.at<int>(label, cv::CC_STAT_TOP) + roi.y,
                       stats_.at<int>(label, cv::CC_STAT_WIDTH),
                       stats_.at<int>(label, cv::CC_STAT_HEIGHT));
    double sum = 0;
    int raw = 0;
    for (int r = box.y; r < box.y + box.height; ++r) {
      const int* l = labels_.ptr<int>(r - roi.y);
      const uchar* d = diff.ptr<uchar>(r);
      const uchar* m = mask_raw.ptr<uchar>(r);
      for (int c = box.x; c < box.x + box.width; ++c)
        if (l[c - roi.x] == label) {
          sum += d[c];
          raw += m[c] ? 1 : 0;
        }
    }
    if (raw < params.min_raw_px) continue;
    Detection det;
    det.bbox_px = cv::Rect2d(box);
    det.area_px = area;
    det.centroid_px = cv::Point2d(ShiftedCentroid(centroids_.at<double>(label, 0), area, roi.x),
                                  ShiftedCentroid(centroids_.at<double>(label, 1), area, roi.y));
    det.mean_diff = sum / area;
    out->detections.push_back(det);
  }
  if (timings) timings->blobs_ms = MsSince(t0);

  out->diff = diff;
  out->valid = valid;
  out->mask_raw = mask_raw;
  out->mask = mask;
  out->ran = true;
}

}  // namespace aw
