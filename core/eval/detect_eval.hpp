// Scores `aerowatch detect` output against ground truth (issue 3):
// - recall: the fraction of ground-truth object-frames (gt.csv rows with consider = 1, within
//   the frames the detector processed) matched by a detection, one-to-one, greedy by IoU, with
//   AOT's extended IoU (a box under 100 px^2 is grown about its centre to 100 px^2 before the
//   IoU) and a match at IoU >= match_iou;
// - false detections per frame: detections overlapping no ground-truth object at IoU >=
//   match_iou (a second fragment of a matched object is not counted as false);
// - homography error: when gt_frames.csv exists, the mean corner reprojection error (px) of the
//   estimated curr_from_prev against the true one, over frames where the estimate was usable,
//   plus the share of frames flagged without a homography.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace aw {

// The IoU of a and b after growing each box with area < min_area about its centre (keeping
// its aspect ratio) to min_area.
double ExtendedIou(const cv::Rect2d& a, const cv::Rect2d& b, double min_area = 100.0);

struct DetectEvalOptions {
  double match_iou = 0.2;
  double min_area_px = 100.0;
  // Recall is also reported for objects at least this size (w and h, px).
  double min_object_side_px = 3.0;
};

struct DetectEvalResult {
  int frames = 0;                  // frames the detector processed
  int gt_objects = 0;              // gt object-frames in those frames
  int gt_matched = 0;              //
  int gt_objects_min_size = 0;     // gt object-frames with w, h >= min_object_side_px
  int gt_matched_min_size = 0;     //
  int detections = 0;              //
  int false_detections = 0;        //
  int frames_with_homography = 0;  //
  double recall() const { return gt_objects ? static_cast<double>(gt_matched) / gt_objects : 0; }
  double recall_min_size() const {
    return gt_objects_min_size ? static_cast<double>(gt_matched_min_size) / gt_objects_min_size : 0;
  }
  double false_per_frame() const {
    return frames ? static_cast<double>(false_detections) / frames : 0;
  }
  // Homography against gt_frames.csv (negative when there was no truth).
  bool has_true_homography = false;
  int homography_frames_compared = 0;
  double homography_error_mean_px = -1;
  double homography_error_median_px = -1;
  double homography_error_max_px = -1;
  double flagged_fraction = 0;  // frames without a usable homography / frames (excl. frame 1)
  nlohmann::json ToJson() const;
};

// gt_dir holds gt.csv (and optionally gt_frames.csv); run_dir holds frames.csv, detections.csv
// and run.json (the frame size). Throws aw::Error(kInputError) naming a missing or bad file.
DetectEvalResult EvaluateDetections(const std::string& gt_dir, const std::string& run_dir,
                                    const DetectEvalOptions& options = {});

}  // namespace aw
