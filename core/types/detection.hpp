// One moving-object detection: a connected component of the motion mask of one frame.
#pragma once

#include <opencv2/core.hpp>

namespace aw {

struct Detection {
  cv::Rect2d bbox_px;       // bounding box in current-frame pixels (top-left x, y; w, h)
  double area_px = 0;       // pixel count of the component (px^2)
  cv::Point2d centroid_px;  // centroid of the component's pixels, current-frame pixels
  double mean_diff = 0;     // mean |difference| over the component (grey levels)
};

}  // namespace aw
