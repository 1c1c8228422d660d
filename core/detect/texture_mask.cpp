#include "core/detect/texture_mask.hpp"

#include <opencv2/imgproc.hpp>

namespace aw {

cv::Mat TextureMasker::LowTextureMask(const cv::Mat& gray, const HomographyParams& params) {
  CV_Assert(gray.type() == CV_8UC1);
  if (grad_kernel_.empty()) grad_kernel_ = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(gray, grad_, cv::MORPH_GRADIENT, grad_kernel_, cv::Point(-1, -1), 1,
                   cv::BORDER_REPLICATE);
  cv::threshold(grad_, edges_, params.texture_edge_grey, 1.0, cv::THRESH_BINARY);
  const int w = params.texture_window_px;
  cv::boxFilter(edges_, density_, CV_32F, cv::Size(w, w), cv::Point(-1, -1), true,
                cv::BORDER_REPLICATE);
  cv::compare(density_, params.texture_max_edge_density, textured_, cv::CMP_GT);
  // Drop the compact textured regions (objects against the sky).
  const double min_area = params.texture_min_region_frac * gray.rows * gray.cols;
  if (min_area > 0) {
    const int n =
        cv::connectedComponentsWithStats(textured_, labels_, stats_, centroids_, 8, CV_32S);
    keep_.assign(static_cast<size_t>(n), 0);
    bool any_dropped = false;
    for (int l = 1; l < n; ++l) {
      keep_[static_cast<size_t>(l)] = stats_.at<int>(l, cv::CC_STAT_AREA) >= min_area ? 255 : 0;
      any_dropped = any_dropped || !keep_[static_cast<size_t>(l)];
    }
    if (any_dropped) {
      for (int r = 0; r < textured_.rows; ++r) {
        uchar* t = textured_.ptr<uchar>(r);
        const int* lb = labels_.ptr<int>(r);
        for (int c = 0; c < textured_.cols; ++c) t[c] = keep_[static_cast<size_t>(lb[c])];
      }
    }
  }
  const cv::Mat* textured = &textured_;
  if (params.texture_margin_px > 0) {
    if (margin_key_ != params.texture_margin_px) {
      const int k = 2 * params.texture_margin_px + 1;
      margin_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
      margin_key_ = params.texture_margin_px;
    }
    cv::dilate(textured_, grown_, margin_kernel_, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
               cv::Scalar(0));
    textured = &grown_;
  }
  cv::Mat out = pool_.Acquire(gray.size(), CV_8UC1);
  cv::bitwise_not(*textured, out);
  return out;
}

}  // namespace aw
