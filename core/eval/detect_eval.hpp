// Scores `aerowatch detect` output against ground truth (issue 3):
// - recall: the fraction of ground-truth object-frames (gt.csv rows with consider = 1, within
//   the frames the detector processed) matched by a detection, one-to-one, greedy by IoU, with
//   AOT's extended IoU (a box under 100 px^2 is grown about its centre to 100 px^2 before the
//   IoU) and a match at IoU >= match_iou;
// - false detections per frame: detections overlapping no ground-truth object at IoU >=
//   match_iou (a second fragment of a matched object is not counted as false);
// - recall on textured ground: the same over the object-frames at least min_object_side_px
//   wide and high whose box is seen against textured ground (gt_frames.csv ground_share_<id> >=
//   min_ground_share; the synthetic renderer's notion of textured, core/synth/renderer.hpp);
// - recall on textured ground by contrast: the same object-frames binned by how far each object
//   stands out from what it hides (gt_frames.csv contrast_gl_<id>, ObjectTruth::contrast_gl,
//   grey levels; bands kContrastBandEdgesGl), and over those with contrast >= min_contrast_gl
//   ("contrasted"). It separates the misses of a target the camera barely shows (a grey wing
//   over grey fields) from the misses of a visible one;
// - homography error: when gt_frames.csv exists, over frames where the estimate was usable
//   (frame 1 excluded), the distance between the images of points of the previous frame under
//   the estimated and under the true curr_from_prev, averaged over four points:
//     whole image:     the image's four corners (extrapolates the ground plane into the sky);
//     textured ground: the four corners of the previous frame's textured ground region
//                      (GroundCornerError; needs gt_frames.csv's textured_top_y_px_* columns,
//                      frames whose previous frame shows no textured ground are not compared);
//   plus the share of frames flagged without a homography.
// Real clips have no gt_frames.csv: their homography and textured-ground numbers are unknown.
#pragma once

#include <map>
#include <string>
#include <utility>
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
  // An object-frame counts as "on textured ground" when at least this share of its box is.
  double min_ground_share = 0.5;
  // A textured-ground object-frame counts as "contrasted" when its contrast against what it
  // hides is at least this (grey levels, 0..255). 24 is twice the adaptive threshold's floor
  // (DetectParams::adaptive_min_threshold, 12): the difference an object leaves is at most its
  // contrast, and about half of it where a target holding its bearing overlaps its own place in
  // the base frame.
  double min_contrast_gl = 24.0;
};

// Lower edges (grey levels) of the contrast bands of DetectEvalResult::contrast_bands; the last
// band is open-ended.
inline constexpr double kContrastBandEdgesGl[] = {0, 8, 16, 24, 32, 48};

// Textured-ground object-frames (and those matched) whose contrast lies in one band.
struct ContrastBand {
  double min_gl = 0, max_gl = 0;  // [min_gl, max_gl); max_gl infinite for the last band
  int objects = 0, matched = 0;
};

// Mean distance (px) between the images under a and under b of the four corners of the
// textured ground region of an image of this size, given its top boundary sampled at
// top_y_px.size() >= 2 evenly spaced columns x_k = k (width - 1) / (n - 1) (the region is every
// (x_k, y) with top_y_px[k] <= y < height; top = height: none in that column). The corners are
// (x_l, top_l), (x_r, top_r), (x_l, height - 1), (x_r, height - 1) with x_l and x_r the first
// and last columns that have textured ground. NaN when no column has any.
double GroundCornerError(const cv::Matx33d& a, const cv::Matx33d& b, cv::Size image,
                         const std::vector<double>& top_y_px);

// A synthetic clip's gt_frames.csv (core/synth/synth_clip.hpp), the parts the evaluations use;
// keys are 0-based frame indices (the file's frames are 1-based) and object ids. Older files
// lack the region, share or contrast columns: their maps are empty and has_* false.
struct GtFramesTruth {
  std::map<int, cv::Matx33d> curr_from_prev;  // rows whose h00..h22 are all finite
  bool has_region = false;                    // textured_top_y_px_* and textured_fraction
  std::map<int, std::vector<double>> textured_top_y_px;
  std::map<int, double> textured_fraction;
  std::map<std::pair<int, int>, double> ground_share;  // (frame, id); empty cells left out
  bool has_contrast = false;                           // contrast_gl_<id> columns
  std::map<std::pair<int, int>, double> contrast_gl;   // (frame, id); empty cells left out
};
// Throws aw::Error(kInputError) naming the file when it cannot be read or lacks frame and
// h00..h22.
GtFramesTruth ReadGtFramesTruth(const std::string& path);

// One frame's numbers (NaN where unknown), for finding outliers.
struct FrameEval {
  int frame_index = 0;  // 0-based
  bool homography_ok = false;
  int inliers = 0;
  double corner_error_px = 0;         // whole-image corners
  double ground_corner_error_px = 0;  // textured-ground corners
  double textured_fraction = 0;       // of the previous frame
  int gt_objects = 0, matched = 0, false_detections = 0;
};

// Mean / median / max of a per-frame error in pixels over `frames_compared` frames (the
// statistics are -1 when no frame was compared).
struct ErrorStatsPx {
  int frames_compared = 0;
  double mean_px = -1;
  double median_px = -1;
  double max_px = -1;
  bool known() const { return frames_compared > 0; }
  static ErrorStatsPx Of(std::vector<double> values_px);
  // Adds `<prefix>_frames_compared`, `<prefix>_mean_px`, `_median_px`, `_max_px` to j (null
  // statistics when unknown).
  void AddToJson(const std::string& prefix, nlohmann::json* j) const;
};

struct DetectEvalResult {
  int frames = 0;                        // frames the detector processed
  int gt_objects = 0;                    // gt object-frames in those frames
  int gt_matched = 0;                    //
  int gt_objects_min_size = 0;           // gt object-frames with w, h >= min_object_side_px
  int gt_matched_min_size = 0;           //
  bool has_ground_truth_region = false;  // gt_frames.csv has ground_share_<id> columns
  int gt_objects_textured = 0;           // of the min-size object-frames, those on textured ground
  int gt_matched_textured = 0;           //
  bool has_contrast = false;             // gt_frames.csv has contrast_gl_<id> columns
  double min_contrast_gl = 0;            // DetectEvalOptions::min_contrast_gl scored with
  int gt_objects_contrasted = 0;  // of the textured ones, those with contrast >= min_contrast_gl
  int gt_matched_contrasted = 0;  //
  // The textured object-frames with a known contrast, by band (empty without contrast truth).
  std::vector<ContrastBand> contrast_bands;
  int detections = 0;              //
  int false_detections = 0;        //
  int frames_with_homography = 0;  //
  double recall() const { return gt_objects ? static_cast<double>(gt_matched) / gt_objects : 0; }
  double recall_min_size() const {
    return gt_objects_min_size ? static_cast<double>(gt_matched_min_size) / gt_objects_min_size : 0;
  }
  double recall_textured_ground() const {
    return gt_objects_textured ? static_cast<double>(gt_matched_textured) / gt_objects_textured : 0;
  }
  double recall_textured_contrasted() const {
    return gt_objects_contrasted
               ? static_cast<double>(gt_matched_contrasted) / gt_objects_contrasted
               : 0;
  }
  double false_per_frame() const {
    return frames ? static_cast<double>(false_detections) / frames : 0;
  }
  // Homography against gt_frames.csv (has_true_homography false when there was no truth):
  // mean corner error over the whole image, and over the textured ground region.
  bool has_true_homography = false;
  ErrorStatsPx homography_error;
  ErrorStatsPx ground_homography_error;
  std::vector<FrameEval> per_frame;  // one per processed frame (not in ToJson)
  double flagged_fraction = 0;       // frames without a usable homography / frames (excl. frame 1)
  // Of those, the share of frames (excl. frame 1) detected with the homography fallback.
  double fallback_fraction = 0;
  nlohmann::json ToJson() const;
};

// gt_dir holds gt.csv (and optionally gt_frames.csv); run_dir holds frames.csv, detections.csv
// and run.json (the frame size). Throws aw::Error(kInputError) naming a missing or bad file.
// The per-frame numbers as CSV with a header: frame (1-based), homography_ok, inliers,
// corner_error_px, ground_corner_error_px, textured_fraction, gt_objects, matched,
// false_detections (empty cells where unknown).
std::string FormatEvalFramesCsv(const std::vector<FrameEval>& frames);

DetectEvalResult EvaluateDetections(const std::string& gt_dir, const std::string& run_dir,
                                    const DetectEvalOptions& options = {});

}  // namespace aw
