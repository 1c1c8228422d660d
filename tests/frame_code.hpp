// Test helper: frames that carry their own index in their pixels, as a 4x4 grid of large
// blocks (16 bits, one bit per block, most significant first), which survives lossy coding.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace aw::test {

// Luma of a set / clear block in gray frames, and the BGR colours used for colour frames
// (their luma is about 190 and 46).
inline constexpr int kOnLuma = 210;
inline constexpr int kOffLuma = 40;

// Fills `frame` (CV_8UC1, CV_8UC3 or CV_16UC1 holding 10-bit values) with the code of `index`.
inline void DrawFrameCode(int index, cv::Mat& frame) {
  const int bw = frame.cols / 4, bh = frame.rows / 4;
  for (int bit = 0; bit < 16; ++bit) {
    const bool on = ((index >> (15 - bit)) & 1) != 0;
    const int bx = bit % 4, by = bit / 4;
    const cv::Rect r(bx * bw, by * bh, bx == 3 ? frame.cols - 3 * bw : bw,
                     by == 3 ? frame.rows - 3 * bh : bh);
    cv::Scalar v;
    if (frame.type() == CV_8UC3)
      v = on ? cv::Scalar(40, 200, 230) : cv::Scalar(200, 30, 20);
    else if (frame.type() == CV_16UC1)
      v = cv::Scalar(on ? kOnLuma * 4 + 3 : kOffLuma * 4 + 1);
    else
      v = cv::Scalar(on ? kOnLuma : kOffLuma);
    frame(r).setTo(v);
  }
}

// Reads the code back from a gray frame (CV_8UC1) by the mean of each block's centre;
// -1 when a block is neither clearly on nor clearly off.
inline int ReadFrameCode(const cv::Mat& gray) {
  const int bw = gray.cols / 4, bh = gray.rows / 4;
  int index = 0;
  for (int bit = 0; bit < 16; ++bit) {
    const int bx = bit % 4, by = bit / 4;
    const int cx = bx * bw + bw / 2, cy = by * bh + bh / 2;
    const int rw = std::max(1, bw / 2), rh = std::max(1, bh / 2);
    const cv::Rect r(cx - rw / 2, cy - rh / 2, rw, rh);
    const double m = cv::mean(gray(r))[0];
    if (m > 150)
      index |= 1 << (15 - bit);
    else if (m > 90)
      return -1;
  }
  return index;
}

}  // namespace aw::test
