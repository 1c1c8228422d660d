#include "core/detect/detector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/homography/homography.hpp"

namespace aw {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Median of the first n values (reorders them).
float MedianOf(std::vector<float>* v, size_t n) {
  auto mid = v->begin() + static_cast<long>(n / 2);
  std::nth_element(v->begin(), mid, v->begin() + static_cast<long>(n));
  return *mid;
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

}  // namespace

GainOffset FitGainOffset(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                         GainFitScratch* s) {
  s->x.clear();
  s->y.clear();
  constexpr int kStep = 4;
  for (int r = 0; r < current.rows; r += kStep) {
    const uchar* p = previous.ptr<uchar>(r);
    const uchar* c = current.ptr<uchar>(r);
    const uchar* v = valid.ptr<uchar>(r);
    for (int col = (r / kStep) % 2 * 2; col < current.cols; col += kStep) {
      // Saturated pixels carry no brightness information.
      if (v[col] && p[col] > 2 && p[col] < 253 && c[col] > 2 && c[col] < 253) {
        s->x.push_back(p[col]);
        s->y.push_back(c[col]);
      }
    }
  }
  GainOffset g;
  const size_t n = s->x.size();
  if (n < 50) return g;
  double cut = 1e30;
  for (int pass = 0; pass < 3; ++pass) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0, w = 0;
    for (size_t i = 0; i < n; ++i) {
      const double x = s->x[i], y = s->y[i];
      if (std::abs(y - (g.gain * x + g.offset)) > cut) continue;
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      w += 1;
    }
    if (w < 50) break;
    const double var = sxx - sx * sx / w;
    if (var < 1e-6 * w) {
      // No spread in brightness: offset only.
      g.gain = 1.0;
      g.offset = (sy - sx) / w;
    } else {
      g.gain = (sxy - sx * sy / w) / var;
      g.offset = (sy - g.gain * sx) / w;
    }
    s->r.resize(n);
    for (size_t i = 0; i < n; ++i)
      s->r[i] = std::abs(s->y[i] - static_cast<float>(g.gain * s->x[i] + g.offset));
    const double sigma = 1.4826 * MedianOf(&s->r, n);
    cut = std::max(2.0, 3.0 * sigma);
  }
  if (!std::isfinite(g.gain) || !std::isfinite(g.offset) || g.gain < 0.2 || g.gain > 5.0)
    return GainOffset{};
  return g;
}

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
  return MaskedMedianInterpolatedCount(image, valid, nullptr);
}

double MaskedMedianInterpolatedCount(const cv::Mat& image, const cv::Mat& valid, long long* count) {
  int hist[256] = {0};
  const long long total = MaskedHistogram(image, valid, hist);
  if (count) *count = total;
  if (total == 0) return -1;
  // The values are |difference|, integers: value i stands for [i - 0.5, i + 0.5) (value 0 for
  // [0, 0.5)); the median is interpolated linearly inside the bin that holds it.
  const double half = total / 2.0;
  long long acc = 0;
  for (int i = 0; i < 256; ++i) {
    if (hist[i] > 0 && acc + hist[i] >= half) {
      const double lo = i == 0 ? 0.0 : i - 0.5, width = i == 0 ? 0.5 : 1.0;
      return lo + width * (half - static_cast<double>(acc)) / hist[i];
    }
    acc += hist[i];
  }
  return 255;
}

void Detector::Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray,
                   const HomographyResult& homography, const DetectParams& params,
                   DetectionFrame* out, StageTimings* timings) {
  *out = DetectionFrame{};
  if (timings) {
    timings->warp_ms = timings->difference_ms = timings->threshold_ms = 0;
    timings->morphology_ms = timings->blobs_ms = 0;
  }
  if (!homography.ok || prev_gray.empty() || curr_gray.empty() ||
      prev_gray.size() != curr_gray.size())
    return;
  const cv::Size size = curr_gray.size();

  // Warp, and the valid region: the previous frame's outline inset by kValidInsetPx, mapped by
  // the homography (exactly the warped, eroded all-ones mask for a plausible homography).
  auto t0 = std::chrono::steady_clock::now();
  cv::warpPerspective(prev_gray, warped_, cv::Mat(homography.curr_from_prev), size,
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat valid = pool_.Acquire(size, CV_8UC1);
  valid.setTo(0);
  {
    const double i = kValidInsetPx;
    const double w = prev_gray.cols - 1.0 - i, h = prev_gray.rows - 1.0 - i;
    const cv::Point2d src[4] = {{i, i}, {w, i}, {w, h}, {i, h}};
    cv::Point poly[4];
    for (int k = 0; k < 4; ++k) {
      const cv::Point2d d = ApplyHomography(homography.curr_from_prev, src[k]);
      // Round inwards a little: shrink towards the centroid by one more pixel.
      poly[k] = cv::Point(cvRound(d.x), cvRound(d.y));
    }
    cv::fillConvexPoly(valid, poly, 4, cv::Scalar(255), cv::LINE_8);
    // The polygon's own outline row/column is interpolated at the edge: drop it too.
    cv::polylines(valid, std::vector<std::vector<cv::Point>>{{poly[0], poly[1], poly[2], poly[3]}},
                  true, cv::Scalar(0), 1 + 2 * kValidInsetPx, cv::LINE_8);
  }
  if (timings) timings->warp_ms = MsSince(t0);

  // Brightness compensation and |difference| (eq. 6).
  t0 = std::chrono::steady_clock::now();
  if (params.brightness_compensation) {
    const GainOffset g = FitGainOffset(warped_, curr_gray, valid, &fit_);
    out->gain = g.gain;
    out->offset = g.offset;
    if (g.gain != 1.0 || g.offset != 0.0) warped_.convertTo(warped_, CV_8U, g.gain, g.offset);
  }
  cv::Mat diff = pool_.Acquire(size, CV_8UC1);
  cv::absdiff(curr_gray, warped_, plain_diff_);  // eq. 6
  if (params.misregistration_tolerance_px > 0) {
    // How far the current pixel lies outside the range of the warped previous frame within
    // +-tolerance px: edges misregistered by less than that (parallax, rolling shutter,
    // interpolation) make no difference, a new object does.
    const int k = 2 * params.misregistration_tolerance_px + 1;
    if (tol_kernel_.rows != k) tol_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {k, k});
    cv::dilate(warped_, hi_, tol_kernel_);
    cv::erode(warped_, lo_, tol_kernel_);
    cv::subtract(curr_gray, hi_, hi_);  // saturating: 0 when inside the range
    cv::subtract(lo_, curr_gray, lo_);
    cv::max(hi_, lo_, diff);
  } else {
    plain_diff_.copyTo(diff);
  }
  cv::bitwise_and(diff, valid, diff);
  if (timings) timings->difference_ms = MsSince(t0);

  // Threshold.
  t0 = std::chrono::steady_clock::now();
  const bool adaptive = params.threshold_mode == ThresholdMode::kAdaptive;
  const auto adaptive_threshold = [&](double median) {
    return std::max(params.adaptive_min_threshold, params.adaptive_k * 1.4826 * median);
  };
  double thr = params.threshold;
  double global_median = 0;
  if (adaptive) {
    // After compensation the signed difference has median ~0, so its MAD is median(|d|).
    // The noise level comes from the plain difference (the tolerant one is mostly 0).
    global_median = std::max(0.0, MaskedMedianInterpolated(plain_diff_, valid));
    out->noise_sigma = 1.4826 * global_median;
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
        const double med = MaskedMedianInterpolatedCount(plain_diff_(r), valid(r), &count);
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
  const int n = cv::connectedComponentsWithStats(mask, labels_, stats_, centroids_, 8, CV_32S);
  for (int label = 1; label < n; ++label) {
    const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
    if (area < params.min_area_px || area > params.max_area_px) continue;
    const cv::Rect box(
        stats_.at<int>(label, cv::CC_STAT_LEFT), stats_.at<int>(label, cv::CC_STAT_TOP),
        stats_.at<int>(label, cv::CC_STAT_WIDTH), stats_.at<int>(label, cv::CC_STAT_HEIGHT));
    double sum = 0;
    int raw = 0;
    for (int r = box.y; r < box.y + box.height; ++r) {
      const int* l = labels_.ptr<int>(r);
      const uchar* d = diff.ptr<uchar>(r);
      const uchar* m = mask_raw.ptr<uchar>(r);
      for (int c = box.x; c < box.x + box.width; ++c)
        if (l[c] == label) {
          sum += d[c];
          raw += m[c] ? 1 : 0;
        }
    }
    if (raw < params.min_raw_px) continue;
    Detection det;
    det.bbox_px = cv::Rect2d(box);
    det.area_px = area;
    det.centroid_px = cv::Point2d(centroids_.at<double>(label, 0), centroids_.at<double>(label, 1));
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
