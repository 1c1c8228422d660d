#include "core/detect/difference.hpp"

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

void FrameDifferencer::Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray,
                           const cv::Matx33d& curr_from_prev, const DetectParams& params,
                           ImagePool* pool, DifferenceImages* out, StageTimings* timings) {
  *out = DifferenceImages{};
  // Warp, and the valid region: the previous frame's outline inset by kValidInsetPx, mapped by
  // the homography (exactly the warped, eroded all-ones mask for a plausible homography).
  const cv::Size size = curr_gray.size();
  auto t0 = std::chrono::steady_clock::now();
  cv::warpPerspective(prev_gray, warped_, cv::Mat(curr_from_prev), size, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat valid = pool->Acquire(size, CV_8UC1);
  valid.setTo(0);
  {
    const double i = kValidInsetPx;
    const double w = prev_gray.cols - 1.0 - i, h = prev_gray.rows - 1.0 - i;
    const cv::Point2d src[4] = {{i, i}, {w, i}, {w, h}, {i, h}};
    cv::Point poly[4];
    for (int k = 0; k < 4; ++k) {
      const cv::Point2d d = ApplyHomography(curr_from_prev, src[k]);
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
    out->gain = g;
    if (g.gain != 1.0 || g.offset != 0.0) warped_.convertTo(warped_, CV_8U, g.gain, g.offset);
  }
  cv::Mat diff = pool->Acquire(size, CV_8UC1);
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

  out->valid = valid;
  out->diff = diff;
  out->plain_diff = plain_diff_;
}

}  // namespace aw
