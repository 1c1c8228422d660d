// The features stage (paper §II.A, Fig. 1): Shi-Tomasi corners, pyramidal Lucas-Kanade tracking
// with a forward-backward check, and the border/quadrant manager that keeps the homography fed.
//
// Stateful: it keeps the live features and the previous frame's pyramid across calls. Frames
// must be given in order; a seek needs Reset() (then the next frame only seeds features) or
// Restore() of a checkpoint taken at the previous frame.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/feature_params.hpp"
#include "core/features/lk_pyramid.hpp"
#include "core/types/frame_result.hpp"

namespace aw {

// The bounded area of Fig. 1 (image minus the border margin) and its four quadrants, in the
// order top-left, top-right, bottom-left, bottom-right.
struct QuadrantLayout {
  cv::Rect bounded;
  std::array<cv::Rect, 4> quadrants;
  static QuadrantLayout For(cv::Size image, int border_margin_px);
  // Quadrant of a point inside `bounded` (0..3), or -1 outside it.
  int QuadrantOf(cv::Point2f p) const;
};

// Shi-Tomasi minimum eigenvalue of the mean gradient structure tensor over a block_size_px
// window centred on p, in (grey levels / px)^2 (0 too close to the edge).
double CornerStrength(const cv::Mat& gray, cv::Point2f p, int block_size_px);

// Reusable Shi-Tomasi corner selection: the same corners, in the same order, as
// cv::goodFeaturesToTrack(image, corners, max_corners, quality_level, min_distance_px, mask,
// block_size_px, false) (points in `image` pixels; `image` may be an ROI, whose surrounding
// pixels then feed the derivatives exactly as in OpenCV), with its scratch kept across calls.
class CornerSelector {
 public:
  void Select(const cv::Mat& image, const cv::Mat& mask, int max_corners, double quality_level,
              double min_distance_px, int block_size_px, std::vector<cv::Point2f>* corners);

 private:
  cv::Mat eig_, dilated_;
  std::vector<const float*> candidates_;
  std::vector<int> cell_head_, next_;
};

class FeatureTracker {
 public:
  // Everything needed to continue tracking from the frame it was taken at.
  struct Checkpoint {
    cv::Mat gray;                     // the frame the features live in (a private copy)
    std::vector<cv::Point2f> points;  // live features in that frame, pixels
    double lk_gain = 1.0;             // brightness scale the frame's LK pyramid was built with
  };

  // Tracks the live features from the previous frame into `gray` (CV_8U), discards lost,
  // forward-backward-inconsistent and border-crossing ones, replenishes the quadrants the
  // manager names, and fills `out` (cleared first). Timings go into pyramid/flow/features_ms.
  void Process(const cv::Mat& gray, const FeatureParams& params, FeatureFrame* out,
               StageTimings* timings);

  // What Process() did in its flow step (FeatureParams::lk_guide_features) is in
  // FeatureFrame::flow.
  using FlowStats = aw::FlowStats;

  // Forgets the previous frame: the next Process() only seeds features.
  void Reset();
  bool has_previous() const { return has_prev_; }
  // Live features in the last processed frame.
  const std::vector<cv::Point2f>& points() const { return points_; }

  // Level `level` of the LK pyramid (gain-scaled as tracked) of the last processed frame, or of
  // the frame before it when `previous` (valid right after Process() of a frame that had a
  // previous one). Empty when that level was not built.
  cv::Mat PyramidLevel(int level, bool previous) const;

  Checkpoint Save() const;
  void Restore(const Checkpoint& c, const FeatureParams& params);

 private:
  // Builds the LK pyramid of gray x gain (gain 1: gray itself).
  void BuildPyramid(const cv::Mat& gray, double gain, const FeatureParams& params, LkPyramid* pyr);
  // Tracks points_[i] for i in idx from the previous pyramid into the new one (`next`) over
  // `levels` levels, from fwd_[i] when use_prediction (else from points_[i]); writes fwd_[i] and
  // status_[i].
  void TrackForward(const std::vector<int>& idx, int next, int levels, bool use_prediction,
                    const FeatureParams& params);
  // Forward-backward verdict fb_ok_[i] for every i in idx (all features when null) whose
  // forward track succeeded.
  void TrackBack(const std::vector<int>* idx, int next, const FeatureParams& params);
  // Guide features tracked over all levels, the others from the guides' homography.
  void GuidedForward(int next, const FeatureParams& params);
  bool Tracked(size_t i) const {
    return status_[i] && std::isfinite(fwd_[i].x) && std::isfinite(fwd_[i].y);
  }
  void Replenish(const cv::Mat& gray, const FeatureParams& params, const QuadrantLayout& layout,
                 FeatureFrame* out);

  LkPyramid pyramids_[2];  // double buffer: [cur_] = last frame, [1 - cur_] = scratch
  int cur_ = 0;
  bool has_prev_ = false;
  cv::Mat prev_gray_;  // header of the last frame (shared with its FrameResult; never written)
  // FeatureParams::lk_gain_normalize: the last frame's pyramid is of prev_gray_ x lk_gain_.
  double lk_gain_ = 1.0;
  std::vector<cv::Point2f> points_;

  // Scratch reused every frame.
  std::vector<cv::Point2f> fwd_, back_from_, back_, corners_;
  std::vector<unsigned char> status_, sub_status_, back_status_, fb_ok_, inliers_;
  std::vector<int> guide_idx_, rest_idx_, retry_idx_, retry_sub_;
  std::vector<cv::Point2f> sub_from_, sub_to_, guide_src_, guide_dst_;
  FlowStats flow_stats_;  // this frame's, copied to FeatureFrame::flow
  cv::Mat mask_, scaled_;
  CornerSelector selector_;
};

}  // namespace aw
