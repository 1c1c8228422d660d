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
// when it holds or is switched off, so an analyst can see what keeps a track from warning.
struct WarningTests {
  bool shown = false;        // the track is shown (TrackReport::shown); only shown tracks warn
  bool probability = false;  // approach probability > warning.probability_threshold
  // Looming evidence (all of the following):
  bool growth_z = false;    // looming fit ok, growth >= warning.min_growth_z standard errors
  bool ttc = false;         // τ finite and <= warning.max_ttc_s
  bool side_growth = true;  // warning.min_side_growth_z (smaller side grows too)
  bool new_size = true;     // warning.min_size_over_past_peak (larger than ever before)
  bool miss = true;         // warning.max_projected_miss_sizes (foretold miss distance small)
  // Not looming evidence: warning.min_edge_distance_frac (a first warning needs the box away
  // from the frame's edges; a track that has warned passes).
  bool edge = true;
  bool Looming() const { return growth_z && ttc && side_growth && new_size && miss; }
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
  // Green: the Kalman estimate after this frame's update (current-frame pixels).
  cv::Rect2d kalman_box_px;
  double log_likelihood = 0;  // l_i of eq. 8
  double probability = 0;     // sigmoid(l_i): approach probability
  double area_growth = 1;     // current detection area / first detection area (ratio)
  // Looming: time to collision (s) and its standard error; NaN when unknown.
  double ttc_s = 0;
  double ttc_sigma_s = 0;
  double growth_per_s = 0;        // d log(size)/dt (1/s); NaN when unknown
  double growth_sigma_per_s = 0;  // its robust standard error (1/s); NaN when unknown
  double bearing_rate_px_s = 0;   // camera-compensated centre drift (px/s); NaN when unknown
  // Confirmed or coasting and, with track.show_window_frames, detected often enough lately:
  // the track has a tracks.csv row in this frame.
  bool shown = false;
  // Current size / largest size before the looming window (warning.min_size_over_past_peak;
  // ratio, NaN while no size has left the window).
  double size_over_past_peak = 0;
  // Bearing rate × τ / current size (warning.max_projected_miss_sizes): the miss distance the
  // line of sight's drift foretells, in object sizes; NaN when the bearing rate or τ is unknown.
  double projected_miss_sizes = 0;
  // The Kalman box's distance to the nearest frame edge (px; negative when it reaches past one),
  // NaN when the frame size is unknown (TrackerInput::frame_size_px).
  double edge_distance_px = 0;
  // The smaller side's growth fit (warning.min_side_growth_z): d log(min(w, h))/dt and its
  // standard error (1/s); NaN when unknown or the test is off.
  double side_growth_per_s = 0;
  double side_growth_sigma_per_s = 0;
  // Frames with a detection among the last track.show_window_frames (all frames while the track
  // is younger), as a ratio over show_frames of them; NaN (and 0 frames) when the window is off.
  double show_hit_ratio = 0;
  int show_frames = 0;
  // The collision test of warning.decision = collision (core/warning/collision.hpp), NaN under
  // another decision or while its estimate is not ok: time to closest approach and its standard
  // deviation (s), miss distance and its standard deviation (target sizes), P(0 <= τ <= horizon and
  // miss <= bound), and p_warn, the decision's probability with the paper's evidence.
  double collision_ttc_s = std::numeric_limits<double>::quiet_NaN();
  double collision_ttc_sigma_s = std::numeric_limits<double>::quiet_NaN();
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
