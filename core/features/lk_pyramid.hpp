// The pyramid cv::calcOpticalFlowPyrLK tracks over, laid out as cv::buildOpticalFlowPyramid
// lays it out with derivatives (per level: the image, then its Scharr derivatives, CV_16SC2
// (d/dx, d/dy), each inside a border of the window size), but with the derivatives computed
// only where LK reads them: around the windows of the points it starts from. LK reads the
// derivatives of its first image only, at each point's window there (the window's top-left
// pixel floor(p / 2^level - (window - 1) / 2) and window + 1 pixels on each side, for the
// bilinear weights), and outside the image it reads the border, which stays 0 as OpenCV's
// constant derivative border is. So LK gives, bit for bit, what it gives on OpenCV's full
// pyramid (tests/lk_pyramid_test.cpp pins both the derivatives and the tracks).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace aw {

class LkPyramid {
 public:
  // Builds the image levels of `gray` (CV_8UC1) for an LK window of window_px x window_px and
  // up to max_level levels above the base (fewer when the image gets smaller than the window,
  // as OpenCV stops). Every derivative is marked not computed; buffers are reused while the
  // size stays the same.
  void Build(const cv::Mat& gray, int window_px, int max_level);

  // Computes the derivatives LK will read when it tracks from `points_px` (base-level pixels)
  // with this pyramid as its first image over levels 0..levels (capped at num_levels() - 1).
  // What is already computed is not computed again.
  void EnsureDerivatives(const std::vector<cv::Point2f>& points_px, int levels);

  // What calcOpticalFlowPyrLK takes: image 0, derivative 0, image 1, derivative 1, ...
  const std::vector<cv::Mat>& lk_levels() const { return lk_; }
  // Level `level`'s image (no border in the header; the border is in memory around it).
  cv::Mat image(int level) const { return lk_[2 * static_cast<size_t>(level)]; }
  int num_levels() const { return static_cast<int>(lk_.size() / 2); }
  // Derivative pixels computed since the last Build, summed over levels (for tests and
  // benchmarks: how much of the full pyramid's derivative work was done).
  long long computed_px() const { return computed_px_; }

 private:
  void ComputeTile(int level, int tx, int ty);

  std::vector<cv::Mat> images_;     // buildOpticalFlowPyramid's output (images only)
  std::vector<cv::Mat> deriv_pad_;  // per level, with a 0 border of the window size
  std::vector<cv::Mat> lk_;
  std::vector<std::vector<std::uint8_t>> done_;  // per level, per tile: computed since Build
  std::vector<int> tiles_x_;
  int window_px_ = 0;
  long long computed_px_ = 0;
};

}  // namespace aw
