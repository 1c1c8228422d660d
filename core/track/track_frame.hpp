// The tracker's output for one frame: ONE immutable value per frame (the pipeline stores it in
// FrameResult::tracks as std::shared_ptr<const TrackFrame>). Boxes are (top-left x, y, w, h).
#pragma once

#include <limits>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aw {

enum class TrackState : int {
  kTentative = 0,  // seen, not yet confirmed (too few consecutive detections)
  kConfirmed = 1,  // detected in this frame and confirmed
  kCoasting = 2,   // confirmed, not detected this frame: the Kalman prediction carries it
  kDeleted = 3,    // ended in this frame (missed too long, or reset by the paper's Fig. 3 rule)
};
const char* TrackStateName(TrackState s);

// The tests of the warning decision (WarningParams) for one track in one frame, each true
// when it holds, so an analyst can see what keeps a track from warning.
struct WarningTests {
  bool shown = false;        // the track is shown (TrackReport::shown); only shown tracks warn
  bool probability = false;  // approach probability > warning.probability_threshold (paper)
  bool collision = false;    // p_warn >= collision.p_star on an estimate that is ok (collision)
};

struct TrackReport {
  int id = 0;
  TrackState state = TrackState::kTentative;
  int first_frame = 0;  // 0-based frame of the track's first detection
  int detections = 0;   // detections associated so far
  // Yellow: the track's last detection before this frame, in that (previous) frame's pixels.
  bool has_prev_box = false;
  cv::Rect2d prev_box_px;
  // Red: the detection associated in this frame (current-frame pixels), index into the input.
  // With fragment grouping (TrackParams::group_*) the box is the group's union box and the
  // index that of the group's largest piece.
  // A weak candidate (TrackerInput::weak_detections) rather than a detection: then
  // detection_index is -1.
  bool has_detection = false;
  cv::Rect2d detection_box_px;
  int detection_index = -1;
  bool detection_weak = false;
  // The weak measurement came from the track-before-detect channel (TrackerInput::tbd_detections).
  bool detection_tbd = false;
  // That candidate's integrated statistic (TrackerInput::tbd_statistics; the units of
  // tbd.threshold), NaN when detection_tbd is false or the input gave none.
  double tbd_statistic = std::numeric_limits<double>::quiet_NaN();
  // Green: the Kalman estimate after this frame's update (current-frame pixels).
  cv::Rect2d kalman_box_px;
  double log_likelihood = 0;  // l_i of eq. 8
  double probability = 0;     // sigmoid(l_i): approach probability
  double area_growth = 1;     // current detection area / first detection area (ratio)
  // Confirmed or coasting and, with track.show_window_frames, detected often enough lately:
  // the track has a tracks.csv row in this frame.
  bool shown = false;
  // Frames with a detection among the last track.show_window_frames (all frames while the track
  // is younger), as a ratio over show_frames of them; NaN (and 0 frames) when the window is off.
  double show_hit_ratio = 0;
  int show_frames = 0;
  // The collision test of warning.decision = collision (core/warning/collision.hpp), NaN under
  // the paper's decision or while the estimate is not ok: time to closest approach τ and its
  // standard deviation (s), miss distance and its standard deviation (target sizes), P(0 <= τ <=
  // horizon and miss <= bound), and p_warn, the decision's probability with the paper's evidence.
  double ttc_s = std::numeric_limits<double>::quiet_NaN();
  double ttc_sigma_s = std::numeric_limits<double>::quiet_NaN();
  double miss_sizes = std::numeric_limits<double>::quiet_NaN();
  double miss_sigma_sizes = std::numeric_limits<double>::quiet_NaN();
  double p_collision = std::numeric_limits<double>::quiet_NaN();
  double p_warn = std::numeric_limits<double>::quiet_NaN();
  WarningTests warning_tests;  // this frame's tests of the warning decision
  // The tests the configured decision needs that fail (FailedWarningTests); "" = may warn.
  std::string warning_blocked_by;
  bool warning = false;          // the warning decision holds in this frame
  int first_warning_frame = -1;  // 0-based frame of the first warning, -1 if none yet
};

struct TrackFrame {
  int frame_index = 0;  // 0-based
  double time_s = 0;
  std::vector<TrackReport> tracks;   // alive tracks and the ones ended in this frame, by id
  int warnings = 0;                  // tracks whose warning holds in this frame
  std::vector<int> new_warning_ids;  // tracks whose first warning is this frame
  int ghosts = 0;                    // input detections dropped as ghosts (ghost_radius_rel)
  double step_ms = 0;  // wall time of Tracker::Step for this frame (set by RunTrackOnFrames)
};

}  // namespace aw
