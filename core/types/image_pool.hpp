// A pool of image buffers for results that are published read-only (FrameResult). A buffer is
// handed out again only once nobody outside the pool holds a reference to it, so a published
// image is never overwritten and steady-state processing allocates nothing.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace aw {

class ImagePool {
 public:
  // A buffer of this size and type that nobody else references (allocated on first need).
  // Its contents are whatever was there before.
  cv::Mat Acquire(cv::Size size, int type);
  size_t size() const { return mats_.size(); }

 private:
  std::vector<cv::Mat> mats_;
};

}  // namespace aw
