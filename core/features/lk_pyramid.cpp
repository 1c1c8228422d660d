#include "core/features/lk_pyramid.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/video/tracking.hpp>

namespace aw {
namespace {

constexpr int kTile = 8;  // derivatives are computed in tiles of 8 x 8 level pixels

}  // namespace

void LkPyramid::Build(const cv::Mat& gray, int window_px, int max_level) {
  CV_Assert(gray.type() == CV_8UC1 && window_px >= 3);
  const cv::Size win(window_px, window_px);
  // No reuse of the input's memory: every level's border is then its own reflection
  // (BORDER_REFLECT_101), the rows and columns OpenCV's Scharr pass reflects to at the edges.
  const int top = cv::buildOpticalFlowPyramid(gray, images_, win, max_level, false,
                                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const size_t n = static_cast<size_t>(top) + 1;
  deriv_pad_.resize(n);
  done_.resize(n);
  tiles_x_.resize(n);
  lk_.resize(2 * n);
  for (size_t l = 0; l < n; ++l) {
    const cv::Size sz = images_[l].size();
    const cv::Size padded(sz.width + 2 * window_px, sz.height + 2 * window_px);
    cv::Mat& pad = deriv_pad_[l];
    if (pad.size() != padded || pad.type() != CV_16SC2 || window_px != window_px_) {
      pad.create(padded, CV_16SC2);
      pad.setTo(0);  // the border, which is never written again
    }
    lk_[2 * l] = images_[l];
    lk_[2 * l + 1] = pad(cv::Rect(window_px, window_px, sz.width, sz.height));
    tiles_x_[l] = (sz.width + kTile - 1) / kTile;
    done_[l].assign(static_cast<size_t>(tiles_x_[l]) * ((sz.height + kTile - 1) / kTile), 0);
  }
  window_px_ = window_px;
  computed_px_ = 0;
}

void LkPyramid::EnsureDerivatives(const std::vector<cv::Point2f>& points_px, int levels) {
  const int top = std::min(levels, num_levels() - 1);
  const float half = (window_px_ - 1) * 0.5f;
  for (int l = 0; l <= top; ++l) {
    const cv::Mat& img = images_[static_cast<size_t>(l)];
    const float scale = static_cast<float>(1.0 / (1 << l));  // as LK scales the points
    std::vector<std::uint8_t>& done = done_[static_cast<size_t>(l)];
    const int tiles_x = tiles_x_[static_cast<size_t>(l)];
    for (const cv::Point2f& p : points_px) {
      const float fx = p.x * scale - half, fy = p.y * scale - half;
      // LK skips a point whose window lies more than a window outside the level.
      if (!(fx > -2.0f * window_px_ && fy > -2.0f * window_px_ && fx < img.cols + window_px_ &&
            fy < img.rows + window_px_))
        continue;
      const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
      // The pixels the window's bilinear reads touch, with one of margin, inside the level.
      const int x0 = std::max(ix - 1, 0), x1 = std::min(ix + window_px_ + 1, img.cols - 1);
      const int y0 = std::max(iy - 1, 0), y1 = std::min(iy + window_px_ + 1, img.rows - 1);
      if (x0 > x1 || y0 > y1) continue;
      for (int ty = y0 / kTile; ty <= y1 / kTile; ++ty)
        for (int tx = x0 / kTile; tx <= x1 / kTile; ++tx) {
          std::uint8_t& d = done[static_cast<size_t>(ty) * tiles_x + tx];
          if (d) continue;
          ComputeTile(l, tx, ty);
          d = 1;
        }
    }
  }
}

void LkPyramid::ComputeTile(int level, int tx, int ty) {
  // OpenCV's Scharr pass of the LK pyramid, per pixel: vertical smoothing t0 = 3 (above +
  // below) + 10 centre and vertical difference t1 = below - above, then dx = t0 right - t0 left,
  // dy = 3 (t1 left + t1 right) + 10 t1 centre, edges reflected (the level's border holds that
  // reflection). Small integers: exact in int16 in any order.
  const cv::Mat& img = images_[static_cast<size_t>(level)];
  cv::Mat& deriv = lk_[2 * static_cast<size_t>(level) + 1];
  const int x0 = tx * kTile, y0 = ty * kTile;
  const int w = std::min(kTile, img.cols - x0), h = std::min(kTile, img.rows - y0);
  const size_t step = img.step[0];
  for (int y = y0; y < y0 + h; ++y) {
    const uchar* r1 = img.ptr<uchar>(y);
    const uchar* r0 = r1 - step;  // row y - 1 or its reflection, in the border
    const uchar* r2 = r1 + step;
    short* out = deriv.ptr<short>(y) + 2 * x0;
    if (w == kTile) {  // reads columns x0 - 1 .. x0 + 8: inside the level's border
      const cv::v_int16x8 c3 = cv::v_setall_s16(3), c10 = cv::v_setall_s16(10);
      const auto vertical = [&](int o, cv::v_int16x8* t0, cv::v_int16x8* t1) {
        const cv::v_int16x8 s0 = cv::v_reinterpret_as_s16(cv::v_load_expand(r0 + o));
        const cv::v_int16x8 s1 = cv::v_reinterpret_as_s16(cv::v_load_expand(r1 + o));
        const cv::v_int16x8 s2 = cv::v_reinterpret_as_s16(cv::v_load_expand(r2 + o));
        *t0 = cv::v_add_wrap(cv::v_mul_wrap(cv::v_add_wrap(s0, s2), c3), cv::v_mul_wrap(s1, c10));
        *t1 = cv::v_sub_wrap(s2, s0);
      };
      cv::v_int16x8 a0, a1, b0, b1, c0, c1;
      vertical(x0 - 1, &a0, &a1);
      vertical(x0, &c0, &c1);
      vertical(x0 + 1, &b0, &b1);
      const cv::v_int16x8 dx = cv::v_sub_wrap(b0, a0);
      const cv::v_int16x8 dy =
          cv::v_add_wrap(cv::v_mul_wrap(cv::v_add_wrap(a1, b1), c3), cv::v_mul_wrap(c1, c10));
      cv::v_int16x8 lo, hi;
      cv::v_zip(dx, dy, lo, hi);
      cv::v_store(out, lo);
      cv::v_store(out + 8, hi);
    } else {
      const auto t0 = [&](int x) { return (r0[x] + r2[x]) * 3 + r1[x] * 10; };
      const auto t1 = [&](int x) { return r2[x] - r0[x]; };
      for (int x = x0; x < x0 + w; ++x, out += 2) {
        out[0] = static_cast<short>(t0(x + 1) - t0(x - 1));
        out[1] = static_cast<short>((t1(x - 1) + t1(x + 1)) * 3 + t1(x) * 10);
      }
    }
  }
  computed_px_ += static_cast<long long>(w) * h;
}

}  // namespace aw
