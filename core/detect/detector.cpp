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

// The adaptive threshold: adaptive_k x the noise sigma, at least adaptive_min_threshold (grey
// levels). sigma = (the noise_quantile of the plain |difference| inside `valid`) / (that quantile
// of |N(0, 1)|): 1.4826 x MAD at 0.5 (after compensation the signed difference has median ~0).
// The quantile comes from the differencer's histogram when it made one. Sets *noise_sigma.
double AdaptiveThreshold(const DetectParams& params, const DifferenceImages& images,
                         double* noise_sigma) {
  const double z = HalfNormalQuantile(params.noise_quantile);
  const double quantile = std::max(
      0.0, images.plain_hist ? HistogramQuantileInterpolated(images.plain_hist, images.plain_count,
                                                             params.noise_quantile)
                             : MaskedQuantileInterpolated(images.plain_diff, images.valid,
                                                          params.noise_quantile, nullptr));
  *noise_sigma = quantile / z;
  return std::max(params.adaptive_min_threshold, params.adaptive_k * quantile / z);
}

// Erosion passes of one frame: detect.erode_iterations, or one when that is 0 and the frame's
// edge allowance exceeds detect.edge_allowance_erode_above (then *eroded_anyway is set).
int ErodePasses(const DetectParams& params, double allowance_used, bool* eroded_anyway) {
  if (params.erode_iterations == 0 && params.edge_allowance_erode_above > 0 &&
      allowance_used > params.edge_allowance_erode_above) {
    *eroded_anyway = true;
    return 1;
  }
  return params.erode_iterations;
}

// Component `label` of `labels` (`box` in frame pixels, the labels image starting at `offset`
// in the frame, its area and centroid there) as a detection when it passes the size filters
// (detect.min_area_px, max_area_px, min_raw_px: pixels of mask_raw it holds).
bool BlobDetection(const cv::Mat& labels, int label, const cv::Rect& box, cv::Point offset,
                   int area, double cx, double cy, const cv::Mat& diff, const cv::Mat& mask_raw,
                   const DetectParams& params, Detection* det) {
  if (area < params.min_area_px || area > params.max_area_px) return false;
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
  if (raw < params.min_raw_px) return false;
  det->bbox_px = cv::Rect2d(box);
  det->area_px = area;
  det->centroid_px =
      cv::Point2d(ShiftedCentroid(cx, area, offset.x), ShiftedCentroid(cy, area, offset.y));
  det->mean_diff = sum / area;
  return true;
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
  DifferenceImages images;
  Difference(curr_gray, base, params, &images, out, timings);

  auto t0 = std::chrono::steady_clock::now();
  const double thr = BaseThreshold(params, images, out);
  cv::Mat mask_raw = pool_.Acquire(size, CV_8UC1);
  if (params.edge_allowance > 0 && base.low_texture.empty())
    out->edge_allowance_used = EdgeAwareThreshold(curr_gray, images, params, thr, &mask_raw);
  else
    cv::threshold(images.diff, mask_raw, thr, 255, cv::THRESH_BINARY);
  const int erode_passes = ErodePasses(params, out->edge_allowance_used, &out->edge_eroded);
  if (timings) timings->threshold_ms = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  cv::Mat mask = pool_.Acquire(size, CV_8UC1);
  const cv::Mat& kept = Morphology(mask_raw, params, erode_passes, &mask);
  if (timings) timings->morphology_ms = MsSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Labelling only the bounding box of the mask's set pixels, its corner on even coordinates
  // (OpenCV labels 2 x 2 blocks in scan order, so the label numbering, the stats and with them
  // the detections' order stay those of the whole frame).
  const cv::Rect set_box = NonZeroBounds(mask);
  if (!set_box.empty()) {
    cv::Rect roi(set_box.x & ~1, set_box.y & ~1, 0, 0);
    roi.width = set_box.br().x - roi.x;
    roi.height = set_box.br().y - roi.y;
    EmitComponents(mask, roi, images.diff, mask_raw, params, &out->detections);
  }
  if (params.weak_seed_ratio > 0 && erode_passes > 0)
    WeakCandidates(images.diff, mask_raw, kept, params, thr, &out->weak_detections);
  if (timings) timings->blobs_ms = MsSince(t0);

  out->diff = images.diff;
  out->valid = images.valid;
  out->mask_raw = mask_raw;
  out->mask = mask;
  out->ran = true;
}

void Detector::Difference(const cv::Mat& curr_gray, const BaselineFrame& base,
                          const DetectParams& params, DifferenceImages* images, DetectionFrame* out,
                          StageTimings* timings) {
  differencer_.Run(base.gray, curr_gray, base.curr_from_base, params, &pool_, images, timings);
  out->gain = images->gain.gain;
  out->offset = images->gain.offset;
  if (!base.low_texture.empty()) {
    // Homography fallback: only the smooth part of the frame (BaselineFrame::low_texture). The
    // noise estimate is taken there too (the differencer's histogram covered the whole frame).
    cv::bitwise_and(images->valid, base.low_texture, images->valid);
    cv::bitwise_and(images->diff, base.low_texture, images->diff);
    images->plain_hist = nullptr;
  }
}

double Detector::BaseThreshold(const DetectParams& params, const DifferenceImages& images,
                               DetectionFrame* out) {
  const double thr = params.threshold_mode == ThresholdMode::kAdaptive
                         ? AdaptiveThreshold(params, images, &out->noise_sigma)
                         : params.threshold;
  out->threshold_used = thr;
  return thr;
}

double Detector::EdgeAwareThreshold(const cv::Mat& curr_gray, const DifferenceImages& images,
                                    const DetectParams& params, double thr, cv::Mat* mask_raw) {
  // Edge strength: the smaller of the two frames' 3x3 grey range.
  if (edge_kernel_.empty()) edge_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(curr_gray, edge_curr_, cv::MORPH_GRADIENT, edge_kernel_);
  cv::morphologyEx(differencer_.warped(), edge_prev_, cv::MORPH_GRADIENT, edge_kernel_);
  cv::min(edge_curr_, edge_prev_, edge_curr_);
  const double allowance =
      params.edge_allowance_scale > 0
          ? MeasuredEdgeAllowance(images.plain_diff, edge_curr_, images.valid,
                                  params.edge_allowance_scale, params.edge_allowance)
          : params.edge_allowance;
  // Integer differences: d > thr + a e exactly when d > floor(thr + a e), one table entry per
  // edge strength (255: never).
  edge_lut_.create(1, 256, CV_8U);
  for (int e = 0; e < 256; ++e)
    edge_lut_.at<uchar>(e) = cv::saturate_cast<uchar>(std::floor(thr + allowance * e));
  cv::LUT(edge_curr_, edge_lut_, edge_prev_);  // edge_prev_ now holds the per-pixel threshold
  cv::compare(images.diff, edge_prev_, *mask_raw, cv::CMP_GT);
  return allowance;
}

void Detector::UpdateKernels(const DetectParams& params) {
  const int shape = MorphShape(params.kernel_shape);
  if (kernel_key_[0] == shape && kernel_key_[1] == params.erode_size_px &&
      kernel_key_[2] == params.dilate_size_px)
    return;
  kernel_erode_ =
      cv::getStructuringElement(shape, cv::Size(params.erode_size_px, params.erode_size_px));
  kernel_dilate_ =
      cv::getStructuringElement(shape, cv::Size(params.dilate_size_px, params.dilate_size_px));
  kernel_key_[0] = shape;
  kernel_key_[1] = params.erode_size_px;
  kernel_key_[2] = params.dilate_size_px;
}

const cv::Mat& Detector::Morphology(const cv::Mat& mask_raw, const DetectParams& params,
                                    int erode_passes, cv::Mat* mask) {
  UpdateKernels(params);
  // cv::erode / cv::dilate (constant 0 border) computed only near the mask's set pixels.
  const cv::Mat* kept = &mask_raw;
  if (erode_passes > 0) {
    SparseMorphology(cv::MORPH_ERODE, mask_raw, kernel_erode_, erode_passes, &tmp_,
                     &morph_scratch_);
    kept = &KeptComponents(tmp_, mask_raw, params, &recon_, &morph_scratch_);
  }
  Dilate(*kept, params, mask);
  return *kept;
}

void Detector::Dilate(const cv::Mat& in, const DetectParams& params, cv::Mat* out) {
  if (params.dilate_iterations > 0)
    SparseMorphology(cv::MORPH_DILATE, in, kernel_dilate_, params.dilate_iterations, out,
                     &morph_scratch_);
  else
    in.copyTo(*out);
}

void Detector::EmitComponents(const cv::Mat& mask, const cv::Rect& roi, const cv::Mat& diff,
                              const cv::Mat& mask_raw, const DetectParams& params,
                              std::vector<Detection>* sink) {
  const int n = cv::connectedComponentsWithStats(mask(roi), labels_, stats_, centroids_, 8, CV_32S);
  for (int label = 1; label < n; ++label) {
    Detection det;
    if (BlobDetection(labels_, label, ComponentBox(stats_, label, roi.tl()), roi.tl(),
                      stats_.at<int>(label, cv::CC_STAT_AREA), centroids_.at<double>(label, 0),
                      centroids_.at<double>(label, 1), diff, mask_raw, params, &det))
      sink->push_back(det);
  }
}

void Detector::WeakCandidates(const cv::Mat& diff, const cv::Mat& mask_raw, const cv::Mat& kept,
                              const DetectParams& params, double thr,
                              std::vector<Detection>* sink) {
  // The components of mask_raw holding a seed above ratio x threshold that erosion did not keep,
  // dilated and labelled as the kept ones.
  cv::threshold(diff, weak_seed_, params.weak_seed_ratio * thr, 255, cv::THRESH_BINARY);
  cv::subtract(weak_seed_, kept, weak_seed_);
  Reconstruct(weak_seed_, mask_raw, &weak_recon_, &morph_scratch_);
  cv::subtract(weak_recon_, kept, weak_recon_);
  Dilate(weak_recon_, params, &weak_mask_);
  const cv::Rect weak_box = NonZeroBounds(weak_mask_);
  if (!weak_box.empty()) EmitComponents(weak_mask_, weak_box, diff, mask_raw, params, sink);
}

}  // namespace aw
