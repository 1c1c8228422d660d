// The result of running the frame-local pipeline on one video frame: ONE immutable value per
// frame that holds every intermediate a view, a writer or the tracker needs. The pipeline makes
// it; everything else only reads it, shared as std::shared_ptr<const FrameResult>.
//
// Contract
// - Coordinates are current-frame pixels (x right, y down, origin at the top-left pixel's
//   centre, i.e. OpenCV's convention) unless a name says `prev_`.
// - Images are cv::Mat headers over buffers that nobody writes once the FrameResult is
//   published (the pipeline takes them from a pool and only reuses a buffer after every
//   FrameResult that referenced it has been released). Never write into them; clone to edit.
// - `frame_index` is 0-based (files we write add 1).
// - Sub-results are plain values grouped by stage (FeatureFrame, HomographyResult,
//   DetectionFrame) so a stage can be rerun and its part replaced without touching the others
//   (see Pipeline::Redetect). Every field has a sensible "not computed" value: empty vectors,
//   empty Mats, ok = false.
// - Tracking output is NOT produced by this pipeline. It lives in the `tracks` slot, filled by
//   the tracker (issue 4) in a copy: `auto r2 = std::make_shared<FrameResult>(*r1);
//   r2->tracks = ...;` (copying is cheap: images are shared headers). TrackFrame is declared
//   here and defined by the tracking code (core/track/track_frame.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types/detection.hpp"

namespace aw {

// Why a feature was dropped this frame.
enum class DiscardReason : std::uint8_t {
  kLost = 0,             // pyramidal LK found no match (status 0, or left the image)
  kForwardBackward = 1,  // tracking back from the current position missed the start
  kBorder = 2,           // moved into the border margin (outside the bounded area of Fig. 1)
};
const char* DiscardReasonName(DiscardReason r);

struct DiscardedFeature {
  cv::Point2f prev_px;  // position in the previous frame (previous-frame pixels)
  cv::Point2f
      curr_px;  // last known position in the current frame (LK estimate; = prev_px for kLost)
  DiscardReason reason = DiscardReason::kLost;
};

// What the flow step of frame k did under guided flow (features.lk_guide_features).
struct FlowStats {
  int guides = 0;          // features searched over all lk_levels to fit the prediction (count)
  int guided = 0;          // features searched from the prediction over lk_guided_levels (count)
  int retried = 0;         // guided features lost or inconsistent, searched again over all
  bool predicted = false;  // the guides gave a homography that predicted the others
};

// Output of the features stage (§II.A, Fig. 1) for frame k.
struct FeatureFrame {
  // Features tracked from frame k-1 into frame k and kept: flow vector i goes from
  // kept_prev_px[i] (previous-frame pixels) to kept_curr_px[i] (current-frame pixels). These
  // pairs are the homography's input. Parallel arrays, same length.
  std::vector<cv::Point2f> kept_prev_px;
  std::vector<cv::Point2f> kept_curr_px;
  // Features detected in frame k by replenishment (drawn green). They have no flow yet.
  std::vector<cv::Point2f> new_px;
  // Features dropped this frame, with the reason (drawn red).
  std::vector<DiscardedFeature> discarded;
  // Live features per quadrant of the bounded area after replenishment, in the order
  // top-left, top-right, bottom-left, bottom-right.
  std::array<int, 4> per_quadrant{0, 0, 0, 0};
  // Bit q set when quadrant q was replenished this frame (same order).
  std::uint8_t replenished_quadrants = 0;
  FlowStats flow;  // guided-flow counts of this frame's tracking step
  // Features alive at the end of the frame (= kept + new).
  int total() const { return static_cast<int>(kept_curr_px.size() + new_px.size()); }
};

// Why a frame has no usable homography.
enum class HomographyStatus : std::uint8_t {
  kOk = 0,
  kNotComputed = 1,    // first frame of a sequence, or decode error: nothing to compare with
  kTooFewMatches = 2,  // fewer correspondences than homography.min_inliers before estimation
  kTooFewInliers = 3,  // the robust estimator's consensus is below homography.min_inliers
  kDegenerate = 4,     // (near-)singular matrix or collinear/duplicate samples only
  kImplausible = 5,    // scale change or anisotropy beyond the params' limits, or a flip
};
const char* HomographyStatusName(HomographyStatus s);

// Output of the homography stage (§II.B) for frame k.
struct HomographyResult {
  // Maps previous-frame pixels to current-frame pixels (homogeneous, h22 = 1). When !ok it is
  // identity or the rejected estimate (for inspection only); never warp with it then.
  cv::Matx33d curr_from_prev = cv::Matx33d::eye();
  bool ok = false;
  HomographyStatus status = HomographyStatus::kNotComputed;
  std::string reason;  // one line for people ("12 inliers < min 20"); empty when ok
  int matches = 0;     // correspondences given to the estimator
  int inliers = 0;     // correspondences within homography.inlier_threshold_px of the refit
  // RMS reprojection error of the inliers under curr_from_prev, current-frame pixels.
  double residual_px = 0;
  int iterations = 0;  // robust-estimator samples drawn
  // homography.photometric_iterations > 0: whether the direct alignment refined the feature
  // estimate, and how far it moved the image corners (mean, px); `photometric_note` says why it
  // was not applied.
  bool photometric_refined = false;
  double photometric_shift_px = 0;
  std::string photometric_note;
  // Per correspondence (parallel to FeatureFrame::kept_*): 1 = inlier of the final model.
  std::vector<std::uint8_t> inlier_mask;
  // Fallback (homography.fallback_model, beyond the paper): when the full model was rejected as
  // unconstrained (the inliers cover too little of the frame, or too few matches or inliers for
  // it: featureless sky over a strip of ground), a lower-DOF model (translation, similarity or
  // affine) fitted robustly to the matches. ok stays false (the frame is still flagged; nothing
  // that needs a registration of the whole frame uses it); fallback = true means
  // fallback_curr_from_prev (previous-frame pixels -> current-frame pixels, h22 = 1) is good enough
  // where the image is smooth, so the detection stage runs on the low-texture part of the frame
  // only (BaselineFrame::low_texture).
  bool fallback = false;
  cv::Matx33d fallback_curr_from_prev = cv::Matx33d::eye();
  int fallback_inliers = 0;         // matches within fallback_inlier_threshold_px of it
  double fallback_residual_px = 0;  // RMS error of those, current-frame pixels
};

// The frame the detection stage differences frame k against (baseline.frames; issue 3, beyond
// the paper). Filled by Pipeline::BeginFrame from its ring of kept frames (core/detect/
// baseline.hpp), so Pipeline::Redetect needs nothing but the FrameResult.
struct BaselineFrame {
  cv::Mat gray;  // CV_8U frame k - frames (shared, read-only); empty when frames = 0
  // Base-frame pixels -> current-frame pixels: the chained curr_from_prev of frames
  // k-frames+1..k (h22 = 1; = homography.curr_from_prev for frames = 1). Identity when
  // frames = 0.
  cv::Matx33d curr_from_base = cv::Matx33d::eye();
  // Frames between the base and frame k: `requested` unless a homography of the chain was not
  // usable or fewer frames were kept (a fallback, flagged by fallback()); 0 = no usable
  // baseline (then the detection stage does not run, as for a frame without a homography).
  int frames = 0;
  int requested = 1;  // baseline.frames when the frame was processed
  // CV_8U 0/255, current-frame size: where the detection stage may run (255 = smooth, low-
  // texture image, where a misregistration of a few px changes |difference| little). Set only
  // on a homography fallback frame (then frames = 1, curr_from_base = the fallback model);
  // empty = everywhere.
  cv::Mat low_texture;
  bool usable() const { return frames > 0 && !gray.empty(); }
  bool fallback() const { return frames < requested; }
};

// Output of the detection stage (§II.C and blobs) for frame k.
struct DetectionFrame {
  // |current - compensated warped previous| (eq. 6), CV_8U, current-frame size; 0 where the
  // warp has no valid previous pixel. Empty when the homography was not usable.
  cv::Mat diff;
  // CV_8U 0/255: 255 where the warped previous frame is defined (eroded by a few px so the
  // warp's border never makes detections). Empty when the homography was not usable.
  cv::Mat valid;
  // CV_8U 0/255 threshold result before morphology, and after erosion+dilation.
  cv::Mat mask_raw;
  cv::Mat mask;
  std::vector<Detection> detections;
  // Weak candidates (detect.weak_seed_ratio; empty when off): components that erosion removed
  // whole but that hold a strong difference, dilated as the detections are, in the same
  // current-frame pixels. Not detections: only the tracker reads them (TrackerInput).
  std::vector<Detection> weak_detections;
  // Threshold applied to `diff`, grey levels (fixed: the parameter; adaptive: k x sigma, floored).
  double threshold_used = 0;
  // Adaptive mode: robust noise sigma (1.4826 x MAD) of the valid difference, grey levels.
  double noise_sigma = 0;
  // Edge allowance (detect.edge_allowance*; 0 when off or on a homography-fallback frame): the
  // threshold at a pixel is threshold_used + this x its edge strength (dimensionless).
  double edge_allowance_used = 0;
  // The allowance was above detect.edge_allowance_erode_above: this frame was eroded.
  bool edge_eroded = false;
  // Brightness compensation: current ~= gain x warped_previous + offset (1, 0 when off).
  double gain = 1.0;
  double offset = 0.0;
  bool ran = false;  // false when skipped (no usable homography): then everything is empty
};

// Output of the track-before-detect channel (core/tbd; tbd.enabled) for frame k: its candidates
// as detections (box, centre, mean_diff = peak filter response in grey levels) in current-frame
// pixels, highest statistic first. Not reported as detections: the tracker takes them as weak
// measurements (TrackerInput::tbd_detections).
struct TbdFrame {
  bool ran = false;                   // false when tbd.enabled is off or the frame failed
  std::vector<Detection> detections;  // the candidates
  std::vector<double> statistic;      // parallel: each one's integrated statistic (TbdCandidate)
  double threshold = 0;               // tbd.threshold the candidates' statistic reached
  // Only for a pipeline asked for them (Pipeline::SetKeepTbdMaps; views), else empty: per cell
  // of cell_px x cell_px current-frame pixels (CV_32F, ceil(width / cell_px) x ceil(height /
  // cell_px) cells, cell (0, 0) at the top left), the larger over both polarities of the pooled
  // small-target filter response (grey levels) and of the integrated statistic S (the units of
  // threshold).
  int cell_px = 0;
  cv::Mat response_gl;
  cv::Mat statistic_map;
};

// Wall-clock time of each stage for this frame, milliseconds (0 when the stage did not run).
struct StageTimings {
  double decode_ms = 0;      // filled by the driver that reads frames
  double pyramid_ms = 0;     // image pyramid of the current frame
  double flow_ms = 0;        // pyramidal LK forward + backward
  double features_ms = 0;    // border/quadrant management and replenishment (Shi-Tomasi)
  double homography_ms = 0;  // robust DLT
  double warp_ms = 0;        // warp of the previous frame and of its validity mask
  double difference_ms = 0;  // brightness compensation and |difference|
  double threshold_ms = 0;   // noise estimate and threshold
  double morphology_ms = 0;  // erosion and dilation
  double blobs_ms = 0;       // connected components
  double tbd_ms = 0;         // track-before-detect channel (tbd.enabled; not in the stage sums)
  double FrameStageMs() const { return pyramid_ms + flow_ms + features_ms + homography_ms; }
  double DetectionStageMs() const {
    return warp_ms + difference_ms + threshold_ms + morphology_ms + blobs_ms;
  }
};

// Per-frame tracker output (tracks with previous box, current detection, Kalman box,
// probability, ttc). Defined by the tracking code; this pipeline leaves the slot empty.
struct TrackFrame;

struct FrameResult {
  int frame_index = 0;  // 0-based index in the video
  double time_s = 0;    // presentation time of the frame, seconds from the start
  cv::Mat gray;         // CV_8U current frame (shared, read-only)
  cv::Mat prev_gray;    // CV_8U previous frame; empty for the first frame
  // What the detection stage differences `gray` against (lets a view or Pipeline::Redetect
  // rerun the detection stage without the video). With baseline.frames = 1 its gray is
  // prev_gray and its homography homography.curr_from_prev.
  BaselineFrame baseline;

  FeatureFrame features;
  HomographyResult homography;
  DetectionFrame detection;
  TbdFrame tbd;
  StageTimings timings;

  // Flags for the timeline and frames.csv.
  bool decode_error = false;  // the frame could not be decoded (gray is empty; nothing ran)
  bool no_homography() const { return !homography.ok; }

  // Slot for the tracker (issue 4); null until the tracker fills it in a copy.
  std::shared_ptr<const TrackFrame> tracks;
};

using FrameResultPtr = std::shared_ptr<const FrameResult>;

}  // namespace aw
