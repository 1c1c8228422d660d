// The reference for `aerowatch bench`: the straightforward OpenCV pipeline a newcomer writes
// from the paper, kept deliberately naive (features from scratch on the whole frame every
// frame, fresh buffers, library defaults), so the benchmark can say how far aerowatch's own
// pipeline is ahead of it on the same frames in the same process.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace aw {

struct TextbookResult {
  bool homography_ok = false;
  int features = 0;
  int components = 0;  // connected components above the area bound, background excluded
};

class TextbookPipeline {
 public:
  // Processes one grayscale frame (CV_8UC1); the first call only stores it.
  TextbookResult Process(const cv::Mat& gray);

 private:
  cv::Mat prev_;
};

}  // namespace aw
