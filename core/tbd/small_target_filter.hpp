// Small-target filter: the close-minus-open (CMO) morphological filter of Lai, Mejias & Ford
// (J. Field Robotics 2011), split by polarity and run on an image pyramid. With a square
// structuring element of side s:
//   dark response   = close(I) - I   (a dark structure narrower than s on a lighter surround)
//   bright response = I - open(I)    (a bright one on a darker surround)
// (their sum is the CMO). Both are 0 on a flat or linear-gradient background (closing and opening
// leave a ramp unchanged) and equal the target's contrast on a target narrower than s. Level l
// of the pyramid (the image halved l times with cv::pyrDown) takes targets about 2^l times
// wider. The responses of every level are max-pooled into a grid of cells (cell_px full-
// resolution px) by their largest or their mean value (TbdParams::pooling); each cell keeps the
// level whose pooled response was largest.
// Buffers are kept between frames: after the first frame of a size, Run allocates nothing.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "core/tbd/tbd_params.hpp"

namespace aw {

enum class Polarity : uint8_t {
  kDark = 0,    // darker than its surround (an aircraft against sky or fields)
  kBright = 1,  // lighter than its surround
};
inline constexpr int kPolarities = 2;

// Cells this close to the image border (cells) hold responses the border distorts: the
// structuring element of the coarsest level is cut by the border there (on a linear ramp the
// clipped opening and closing leave a response up to the ramp's rise over half the element).
int UntrustedBorderCells(const TbdParams& params);

class SmallTargetFilter {
 public:
  static constexpr int kMaxLevels = 3;

  // Filters `gray` (CV_8UC1) at params.levels levels with params.structuring_px and pools into
  // cells of params.cell_px (params must pass Check()).
  void Run(const cv::Mat& gray, const TbdParams& params);

  // Per cell (grid of ceil(width / cell_px) x ceil(height / cell_px)): the largest over all
  // levels of the pooled response of polarity p over the cell's pixels (CV_32F, grey levels
  // 0..255), and the level that gave it (CV_8U).
  const cv::Mat& pooled(Polarity p) const { return pooled_[static_cast<int>(p)]; }
  const cv::Mat& pooled_level(Polarity p) const { return pooled_level_[static_cast<int>(p)]; }
  cv::Size grid() const { return pooled_[0].size(); }
  int levels() const { return levels_; }
  int cell_px() const { return cell_px_; }

  // Response of polarity p at pixel (x, y) of level l (grey levels; coordinates of that level's
  // image, which has the full-resolution size halved l times, rounding up).
  int Response(Polarity p, int level, int x, int y) const {
    const int v = image_[level].at<uint8_t>(y, x);
    return p == Polarity::kDark ? close_[level].at<uint8_t>(y, x) - v
                                : v - open_[level].at<uint8_t>(y, x);
  }
  const cv::Mat& level_image(int level) const { return image_[level]; }

  // The full-resolution response of polarity p at level 0 as an image (CV_8U), for views and
  // tests; computed on demand into `out`.
  void ResponseImage(Polarity p, int level, cv::Mat* out) const;

 private:
  void Pool(int level, int block, bool mean);
  int levels_ = 0, cell_px_ = 0;
  cv::Mat image_[kMaxLevels];                         // level 0 is a view of the caller's frame
  cv::Mat dilated_[kMaxLevels], eroded_[kMaxLevels];  // scratch per level
  cv::Mat close_[kMaxLevels], open_[kMaxLevels];
  cv::Mat pooled_[kPolarities];
  cv::Mat pooled_level_[kPolarities];
  cv::Mat row_acc_[kPolarities];  // one row of a level: max or sum over the current cell row's rows
};

}  // namespace aw
