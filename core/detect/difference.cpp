#include "core/detect/difference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "core/detect/perspective_warp.hpp"
#include "core/detect/row_scan.hpp"
#include "core/homography/homography.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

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

// pd = |c - w|, and d = pd & v (d may be null), from x = `from` on.
__attribute__((target_clones("avx2", "default"))) void AbsDiffMask(
    const uchar* __restrict c, const uchar* __restrict w, const uchar* __restrict v,
    uchar* __restrict pd, uchar* __restrict d, int from, int n) {
  if (d) {
    for (int x = from; x < n; ++x) {
      const uchar a = static_cast<uchar>(std::max(c[x], w[x]) - std::min(c[x], w[x]));
      pd[x] = a;
      d[x] = a & v[x];
    }
  } else {
    for (int x = from; x < n; ++x)
      pd[x] = static_cast<uchar>(std::max(c[x], w[x]) - std::min(c[x], w[x]));
  }
}

#if defined(__x86_64__)
// The table and AbsDiffMask for the first n / 32 x 32 pixels, 32 at a time: the table through
// four 8-lane gathers of its 32-bit copy (values 0..255, so the packs are exact). Integer
// only: the same bytes as the scalar loops. Returns how many pixels it did.
__attribute__((target("avx2"))) int CompensateAbsDiffAvx2(const uchar* c, uchar* w, const uchar* v,
                                                          const int* table, uchar* pd, uchar* d,
                                                          int n) {
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  int x = 0;
  for (; x + 32 <= n; x += 32) {
    __m256i wv;
    if (table) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + x));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + x + 16));
      const __m256i g0 = _mm256_i32gather_epi32(table, _mm256_cvtepu8_epi32(a), 4);
      const __m256i g1 =
          _mm256_i32gather_epi32(table, _mm256_cvtepu8_epi32(_mm_srli_si128(a, 8)), 4);
      const __m256i g2 = _mm256_i32gather_epi32(table, _mm256_cvtepu8_epi32(b), 4);
      const __m256i g3 =
          _mm256_i32gather_epi32(table, _mm256_cvtepu8_epi32(_mm_srli_si128(b, 8)), 4);
      // Per 128-bit lane the packs give dwords (g0, g1, g2, g3) of that lane's 4 pixels each;
      // the permutation puts the 8 dwords back in pixel order.
      const __m256i p =
          _mm256_packus_epi16(_mm256_packus_epi32(g0, g1), _mm256_packus_epi32(g2, g3));
      wv = _mm256_permutevar8x32_epi32(p, order);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(w + x), wv);
    } else {
      wv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(w + x));
    }
    const __m256i cv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + x));
    const __m256i a = _mm256_sub_epi8(_mm256_max_epu8(cv, wv), _mm256_min_epu8(cv, wv));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(pd + x), a);
    if (d)
      _mm256_storeu_si256(
          reinterpret_cast<__m256i*>(d + x),
          _mm256_and_si256(a, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + x))));
  }
  return x;
}

// Static initialisation may run before libgcc's CPU probe: run it first.
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}();
#endif

// The number of non-zero bytes of v[0, n).
__attribute__((target_clones("avx2", "default"))) int CountNonZero(const uchar* __restrict v,
                                                                   int n) {
  int count = 0;
  for (int x = 0; x < n; ++x) count += v[x] != 0;
  return count;
}

}  // namespace

namespace {

constexpr int kGainSampleStep = 4;

#if defined(__x86_64__)
// Bit k set when pixel k of the 32 is valid and unsaturated in both frames (the sample test
// below, for every column; the caller keeps its own columns).
__attribute__((target("avx2"))) unsigned UsableGainPixels32(const uchar* p, const uchar* c,
                                                            const uchar* v) {
  const __m256i lo = _mm256_set1_epi8(3), hi = _mm256_set1_epi8(static_cast<char>(252));
  const __m256i vp = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  const __m256i vc = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c));
  const __m256i vv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v));
  // a in [3, 252] exactly when clamping it to that range leaves it unchanged.
  const __m256i p_ok = _mm256_cmpeq_epi8(_mm256_min_epu8(_mm256_max_epu8(vp, lo), hi), vp);
  const __m256i c_ok = _mm256_cmpeq_epi8(_mm256_min_epu8(_mm256_max_epu8(vc, lo), hi), vc);
  const __m256i ok = _mm256_andnot_si256(_mm256_cmpeq_epi8(vv, _mm256_setzero_si256()),
                                         _mm256_and_si256(p_ok, c_ok));
  return static_cast<unsigned>(_mm256_movemask_epi8(ok));
}
#endif

// Calls f(previous, current) for each of the fit's samples, in row-major order: every 4th
// pixel of every 4th row (shifted by 2 on alternate sample rows), valid and unsaturated.
template <typename F>
void ForEachGainSample(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                       F&& f) {
  for (int r = 0; r < current.rows; r += kGainSampleStep) {
    const uchar* p = previous.ptr<uchar>(r);
    const uchar* c = current.ptr<uchar>(r);
    const uchar* v = valid.ptr<uchar>(r);
    const int start = (r / kGainSampleStep) % 2 * 2;
    int col = start;
#if defined(__x86_64__)
    if (kHaveAvx2) {
      const unsigned columns = 0x11111111u << start;  // x is a multiple of 4
      int x = 0;
      for (; x + 32 <= current.cols; x += 32)
        for (unsigned m = UsableGainPixels32(p + x, c + x, v + x) & columns; m != 0; m &= m - 1) {
          const int k = x + __builtin_ctz(m);
          f(p[k], c[k]);
        }
      col = x + start;
    }
#endif
    for (; col < current.cols; col += kGainSampleStep) {
      // Saturated pixels carry no brightness information.
      if (v[col] && p[col] > 2 && p[col] < 253 && c[col] > 2 && c[col] < 253) f(p[col], c[col]);
    }
  }
}

// The value at which the running count of (value, count) pairs, taken in increasing order, first
// exceeds `mid` (mid = n / 2: the reference's nth_element position), 0 when it never does. As
// sorting and scanning gives, but by selection, in expected linear time: the pairs before the
// pivot nth_element places are not larger than it and those after not smaller, so the running
// counts at the pivot are those of the sorted order (equal pairs are interchangeable).
float WeightedMedian(std::vector<std::pair<float, int>>* v, long long mid) {
  auto lo = v->begin(), hi = v->end();
  long long acc = 0;
  while (hi - lo > 16) {
    const auto k = lo + (hi - lo) / 2;
    std::nth_element(lo, k, hi);
    long long left = 0;
    for (auto it = lo; it != k; ++it) left += it->second;
    if (acc + left > mid) {
      hi = k;
      continue;
    }
    acc += left + k->second;
    if (acc > mid) return k->first;
    lo = k + 1;
  }
  std::sort(lo, hi);
  for (auto it = lo; it != hi; ++it) {
    acc += it->second;
    if (acc > mid) return it->first;
  }
  return 0;
}

// FitGainOffsetSamples on the joint histogram: every sample of one (x, y) bin has the same
// residual and inlier test, the sums are of small integers (exact in double in any order), and
// the median of the residuals is the n/2-th of the bins sorted by residual, counted with
// multiplicity; so the result is the reference's, bit for bit.
GainOffset FitGainOffsetJoint(GainFitScratch* s, long long n) {
  GainOffset g;
  if (n < 50) return g;
  double cut = 1e30;
  for (int pass = 0; pass < 3; ++pass) {
    long long sx = 0, sy = 0, sxx = 0, sxy = 0, w = 0;
    for (const int bin : s->bins) {
      const int xi = bin >> 8, yi = bin & 255;
      const double x = xi, y = yi;
      if (std::abs(y - (g.gain * x + g.offset)) > cut) continue;
      const long long c = s->joint[static_cast<size_t>(bin)];
      sx += c * xi;
      sy += c * yi;
      sxx += c * xi * xi;
      sxy += c * xi * yi;
      w += c;
    }
    if (w < 50) break;
    const double dsx = static_cast<double>(sx), dsy = static_cast<double>(sy),
                 dsxx = static_cast<double>(sxx), dsxy = static_cast<double>(sxy),
                 dw = static_cast<double>(w);
    const double var = dsxx - dsx * dsx / dw;
    if (var < 1e-6 * dw) {
      g.gain = 1.0;
      g.offset = (dsy - dsx) / dw;
    } else {
      g.gain = (dsxy - dsx * dsy / dw) / var;
      g.offset = (dsy - g.gain * dsx) / dw;
    }
    s->residuals.clear();
    for (const int bin : s->bins) {
      const float x = static_cast<float>(bin >> 8), y = static_cast<float>(bin & 255);
      s->residuals.emplace_back(std::abs(y - static_cast<float>(g.gain * x + g.offset)),
                                s->joint[static_cast<size_t>(bin)]);
    }
    const double sigma = 1.4826 * WeightedMedian(&s->residuals, n / 2);
    cut = std::max(2.0, 3.0 * sigma);
  }
  if (!std::isfinite(g.gain) || !std::isfinite(g.offset) || g.gain < 0.2 || g.gain > 5.0)
    return GainOffset{};
  return g;
}

}  // namespace

int DifferenceRow(const uchar* c, uchar* w, const uchar* v, const int* table, uchar* pd, uchar* d,
                  int n, int* hist) {
  int x = 0;
#if defined(__x86_64__)
  if (kHaveAvx2) x = CompensateAbsDiffAvx2(c, w, v, table, pd, d, n);
#endif
  if (table)
    for (int k = x; k < n; ++k) w[k] = static_cast<uchar>(table[w[k]]);
  AbsDiffMask(c, w, v, pd, d, x, n);
  // The noise histogram: `valid` is, row by row, one run (the inset outline of a convex
  // quadrilateral), counted without a test per pixel; any other row pixel by pixel. Consecutive
  // pixels go to different sub-histograms, so a run of equal values does not wait on its own
  // previous increment.
  const int x0 = FirstNonZero(v, 0, n);
  const int x1 = EndOfNonZero(v, x0, n);
  const int count = CountNonZero(v + x0, x1 - x0);
  int* __restrict h0 = hist;
  int* __restrict h1 = hist + 256;
  int* __restrict h2 = hist + 512;
  int* __restrict h3 = hist + 768;
  if (count == x1 - x0) {
    int k = x0;
    for (; k + 4 <= x1; k += 4) {
      ++h0[pd[k]];
      ++h1[pd[k + 1]];
      ++h2[pd[k + 2]];
      ++h3[pd[k + 3]];
    }
    for (; k < x1; ++k) ++h0[pd[k]];
  } else {
    for (int k = x0; k < x1; ++k)
      if (v[k]) ++hist[(k & 3) * 256 + pd[k]];
  }
  return count;
}

void CollectGainSamples(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                        GainFitScratch* s) {
  s->x.clear();
  s->y.clear();
  ForEachGainSample(previous, current, valid, [s](uchar p, uchar c) {
    s->x.push_back(p);
    s->y.push_back(c);
  });
}

GainOffset FitGainOffset(const cv::Mat& previous, const cv::Mat& current, const cv::Mat& valid,
                         GainFitScratch* s) {
  s->joint.resize(256 * 256);  // zero-filled once; the bins used are zeroed again below
  s->bins.clear();
  long long n = 0;
  int* joint = s->joint.data();
  ForEachGainSample(previous, current, valid, [&](uchar p, uchar c) {
    const int bin = p << 8 | c;
    if (joint[bin]++ == 0) s->bins.push_back(bin);
    ++n;
  });
  const GainOffset g = FitGainOffsetJoint(s, n);
  for (const int bin : s->bins) joint[bin] = 0;
  return g;
}

GainOffset FitGainOffsetSamples(GainFitScratch* s) {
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

double HistogramQuantileInterpolated(const int* hist, long long total, double q) {
  if (total == 0) return -1;
  // The values are |difference|, integers: value i stands for [i - 0.5, i + 0.5) (value 0 for
  // [0, 0.5)); the quantile is interpolated linearly inside the bin that holds it.
  const double half = static_cast<double>(total) * q;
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

void FrameDifferencer::Run(const cv::Mat& prev_gray, const cv::Mat& curr_gray,
                           const cv::Matx33d& curr_from_prev, const DetectParams& params,
                           ImagePool* pool, DifferenceImages* out, StageTimings* timings) {
  *out = DifferenceImages{};
  // The valid region: the previous frame's outline inset by kValidInsetPx, mapped by the
  // homography (exactly the warped, eroded all-ones mask for a plausible homography).
  const cv::Size size = curr_gray.size();
  auto t0 = std::chrono::steady_clock::now();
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
    const cv::Point* outline = poly;
    const int corners = 4;
    cv::polylines(valid, &outline, &corners, 1, true, cv::Scalar(0), 1 + 2 * kValidInsetPx,
                  cv::LINE_8);  // the pointer overload: no per-frame vector
  }
  // The warp, bit for bit cv::warpPerspective(INTER_LINEAR, constant 0 border), in row strips.
  const PerspectiveWarp warp(prev_gray, curr_from_prev, size);
  warped_.create(size, CV_8UC1);
  const int strips = std::clamp(size.height / 32, 1, 8);
  const int width = size.width;
  const auto strip_rows = [&](int strip) {
    return cv::Range(size.height * strip / strips, size.height * (strip + 1) / strips);
  };
  cv::parallel_for_(
      cv::Range(0, strips),
      [&](const cv::Range& range) {
        for (int strip = range.start; strip < range.end; ++strip) {
          const cv::Range rows = strip_rows(strip);
          for (int y = rows.start; y < rows.end; ++y) warp.Row(y, 0, width, warped_.ptr<uchar>(y));
        }
      },
      strips);
  if (timings) timings->warp_ms = MsSince(t0);

  // Brightness compensation, |difference| (eq. 6), the mask and the noise histogram in one
  // pass over the rows.
  t0 = std::chrono::steady_clock::now();
  uchar lut[256];
  bool compensate = false;
  if (params.brightness_compensation) {
    const GainOffset g = FitGainOffset(warped_, curr_gray, valid, &fit_);
    out->gain = g;
    if (g.gain != 1.0 || g.offset != 0.0) {
      GainTable(g, lut);
      compensate = true;
    }
  }
  cv::Mat diff = pool->Acquire(size, CV_8UC1);
  plain_diff_.create(size, CV_8UC1);
  hist_buf_.resize(static_cast<size_t>(strips));
  strip_count_.resize(static_cast<size_t>(strips));
  if (compensate)
    for (int k = 0; k < 256; ++k) lut32_[static_cast<size_t>(k)] = lut[k];
  const int* table = compensate ? lut32_.data() : nullptr;
  cv::parallel_for_(
      cv::Range(0, strips),
      [&](const cv::Range& range) {
        for (int strip = range.start; strip < range.end; ++strip) {
          int* hist = hist_buf_[static_cast<size_t>(strip)].data();
          std::fill(hist, hist + 4 * 256, 0);
          long long n = 0;
          const cv::Range rows = strip_rows(strip);
          for (int y = rows.start; y < rows.end; ++y)
            n += DifferenceRow(curr_gray.ptr<uchar>(y), warped_.ptr<uchar>(y), valid.ptr<uchar>(y),
                               table, plain_diff_.ptr<uchar>(y), diff.ptr<uchar>(y), width, hist);
          strip_count_[static_cast<size_t>(strip)] = n;
        }
      },
      strips);
  hist_.fill(0);
  long long count = 0;
  for (int strip = 0; strip < strips; ++strip) {
    const int* h = hist_buf_[static_cast<size_t>(strip)].data();
    for (int k = 0; k < 256; ++k)
      hist_[static_cast<size_t>(k)] += h[k] + h[256 + k] + h[512 + k] + h[768 + k];
    count += strip_count_[static_cast<size_t>(strip)];
  }
  if (timings) timings->difference_ms = MsSince(t0);

  out->valid = valid;
  out->diff = diff;
  out->plain_diff = plain_diff_;
  out->plain_hist = hist_.data();
  out->plain_count = count;
}

void GainTable(const GainOffset& g, unsigned char table[256]) {
  uchar ramp[256];
  for (int k = 0; k < 256; ++k) ramp[k] = static_cast<uchar>(k);
  cv::Mat out(1, 256, CV_8UC1, table);
  cv::Mat(1, 256, CV_8UC1, ramp).convertTo(out, CV_8U, g.gain, g.offset);
}

}  // namespace aw
