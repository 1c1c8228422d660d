// Bilinear perspective warp of a CV_8UC1 image, row by row or pixel by pixel, giving exactly the
// bytes cv::warpPerspective(src, dst, curr_from_prev, size, INTER_LINEAR, BORDER_CONSTANT, 0)
// gives with OpenCV 4.6 (same inverse, same 64-column blocks of the map, the same 5-bit
// sub-pixel fixed point and 15-bit weights). It lets a caller fuse the warp with what follows
// it in one pass over the current frame, or sample the warped image at a few pixels without
// warping the whole frame. tests/perspective_warp_test.cpp pins the byte equality.
#pragma once

#include <opencv2/core.hpp>

namespace aw {

class PerspectiveWarp {
 public:
  // src: the previous frame, CV_8UC1 (kept by reference: it must outlive the calls below).
  // curr_from_prev maps previous-frame pixels to current-frame pixels; dst_size is the current
  // frame's size.
  PerspectiveWarp(const cv::Mat& src, const cv::Matx33d& curr_from_prev, cv::Size dst_size);

  // The warped image at current-frame pixels (x, y), x in [x_begin, x_end) of row y, to out[0..).
  void Row(int y, int x_begin, int x_end, uchar* out) const;
  // The warped image at one current-frame pixel.
  uchar At(int x, int y) const;

  cv::Size dst_size() const { return dst_size_; }

 private:
  // Fixed-point source position of destination pixels [x, x + n) of row y, n <= block width
  // and inside one block: X, Y in 1/32 px.
  void Coords(int y, int x, int n, int* fx, int* fy) const;
  uchar Sample(int fx, int fy) const;

  const cv::Mat& src_;
  cv::Size dst_size_;
  double m_[9];  // prev_from_curr, row-major
  int block_w_ = 64;
};

// The instruction sets the warp's vector paths may use, each up to what the CPU has. Every path
// gives the same bytes; the default allows all, and tests run each in turn.
enum class WarpIsa { kBaseline, kAvx, kAvx2, kAvx512 };
// Allows the paths up to `isa` (process-wide); returns the previous limit.
WarpIsa LimitWarpIsa(WarpIsa isa);

// The whole warped image into *dst (allocated once per size), as cv::warpPerspective would.
void WarpPerspectiveExact(const cv::Mat& src, const cv::Matx33d& curr_from_prev, cv::Size size,
                          cv::Mat* dst);

}  // namespace aw
