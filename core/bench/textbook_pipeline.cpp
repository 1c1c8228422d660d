#include "core/bench/textbook_pipeline.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace aw {

TextbookResult TextbookPipeline::Process(const cv::Mat& gray) {
  TextbookResult result;
  if (prev_.empty()) {
    prev_ = gray.clone();
    return result;
  }
  std::vector<cv::Point2f> prev_pts;
  cv::goodFeaturesToTrack(prev_, prev_pts, 300, 0.01, 10);
  result.features = static_cast<int>(prev_pts.size());
  std::vector<cv::Point2f> curr_pts;
  std::vector<unsigned char> status;
  std::vector<float> err;
  if (!prev_pts.empty()) cv::calcOpticalFlowPyrLK(prev_, gray, prev_pts, curr_pts, status, err);
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < status.size(); ++i) {
    if (status[i]) {
      a.push_back(prev_pts[i]);
      b.push_back(curr_pts[i]);
    }
  }
  cv::Mat h;
  if (a.size() >= 4) h = cv::findHomography(a, b, cv::RANSAC, 3.0);
  if (!h.empty()) {
    result.homography_ok = true;
    cv::Mat warped, diff, mask;
    cv::warpPerspective(prev_, warped, h, gray.size());
    cv::absdiff(warped, gray, diff);
    cv::threshold(diff, mask, 25, 255, cv::THRESH_BINARY);
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    cv::erode(mask, mask, kernel);
    cv::dilate(mask, mask, kernel, cv::Point(-1, -1), 2);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
    for (int i = 1; i < n; ++i)
      if (stats.at<int>(i, cv::CC_STAT_AREA) >= 6) ++result.components;
  }
  prev_ = gray.clone();
  return result;
}

}  // namespace aw
