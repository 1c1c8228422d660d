// Multiple-target tracker (paper §III): association (MTIM), hypotheses (eqs. 7-8), a Kalman
// filter per track (eqs. 9-10), and beyond the paper camera-motion compensation, gated optimal
// assignment, a lifecycle and the collision decision (core/warning/collision.hpp). Which parts
// run is chosen by Params (see core/params/track_params.hpp).
//
// The tracker is a plain value: copy it to checkpoint, assign the copy back to restore (the
// GUI replays tracking from a checkpoint when a track.* slider moves).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/homography/camera_rotation.hpp"
#include "core/params/params.hpp"
#include "core/track/kalman_box.hpp"
#include "core/track/track_frame.hpp"
#include "core/types/detection.hpp"
#include "core/warning/collision.hpp"

namespace aw {

struct TrackerInput {
  int frame_index = 0;  // 0-based; frames must be fed in increasing order
  double time_s = 0;
  const std::vector<Detection>* detections = nullptr;  // current-frame pixels (may be null)
  // Weak candidates (DetectionFrame::weak_detections; may be null): a confirmed or coasting
  // track that no detection matched takes the nearest one inside its gate; they start no track.
  const std::vector<Detection>* weak_detections = nullptr;
  // Candidates of the track-before-detect channel (FrameResult::tbd; may be null): taken as the
  // weak candidates are, by the tracks the weak ones left without a measurement, with no
  // per-frame cap.
  const std::vector<Detection>* tbd_detections = nullptr;
  // Parallel to tbd_detections (may be null): each candidate's statistic (TbdFrame::statistic),
  // reported with the track that takes it (TrackReport::tbd_statistic).
  const std::vector<double>* tbd_statistics = nullptr;
  cv::Matx33d curr_from_prev = cv::Matx33d::eye();  // previous -> current frame pixels
  bool homography_ok = false;  // false: curr_from_prev is not used (treated as no motion)
  // The frame's size (px); empty = unknown (the last known size is kept; until one is known
  // the collision decision has no camera and no track warns under it).
  cv::Size frame_size_px;
};

// The tests of t that `decision` needs and that fail, as names joined by '|' in WarningTests'
// order ("" when the track may warn): "shown", then "probability" (paper) or "collision".
std::string FailedWarningTests(const WarningTests& t, WarningDecision decision);

// One test of the warning decision as an analyst reads it (DescribeWarningTests).
struct WarningTestLine {
  const char* name = "";  // as in FailedWarningTests: "shown", "probability", "collision"
  bool used = false;      // the configured decision (warning.decision) has the test
  bool holds = false;     // WarningTests' verdict in this frame
  std::string text;  // the measured value against its bound, e.g. "z 2.10 (>= 3.00), growth 0.52/s"
};
// Every test of WarningTests, in its order, for one track report of the tracker run with p.
std::vector<WarningTestLine> DescribeWarningTests(const TrackReport& r, const Params& p);

class Tracker {
 public:
  explicit Tracker(const Params& params = Params{});

  TrackFrame Step(const TrackerInput& in);

  const Params& params() const { return params_; }
  int next_id() const { return next_id_; }

 private:
  struct Track {
    int id = 0;
    TrackState state = TrackState::kTentative;
    int first_frame = 0;
    int detections = 0;
    int consecutive_hits = 0;
    int misses = 0;
    KalmanBox kf;
    bool velocity_init = false;
    BoxMeas last_meas;          // last detection, raw (its own frame's pixels)
    cv::Rect2d last_box_px;     // same as a rectangle (the yellow box)
    cv::Point2d ref_centre_px;  // last detection centre, compensated when enabled
    double last_area_px = 0;
    double first_area_px = 0;
    double log_likelihood = 0;
    // track.ghost_radius_rel > 0: the detection boxes of the last baseline.frames frames, by
    // frame, carried into the current frame's pixels (centre mapped, size kept).
    std::deque<std::pair<int, cv::Rect2d>> recent_boxes_px;
    // Detection per frame since birth, newest in bit 0 (track.show_window_frames).
    uint64_t hit_bits = 0;
    int frames_alive = 0;
    // warning.decision = collision: the track's τ / miss filter (fed its strong boxes) and the
    // time it was last moved to (s); collision_ready once it has the camera's intrinsics.
    CollisionFilter collision;
    double collision_time_s = 0;
    bool collision_ready = false;
    bool warning = false;
    int first_warning_frame = -1;
    bool was_confirmed = false;  // deleted tracks: it had been confirmed before it was deleted
    int deleted_frame = -1;      // deleted tracks: frame index of the deletion
  };

  // Per input detection: 1 when it is a track's ghost (track.ghost_radius_rel).
  std::vector<char> GhostDetections(const std::vector<Detection>& input, int frame_index) const;
  Track NewTrack(const Detection& d, int frame);
  // Distance gate after `misses` frames without detection (px).
  double MatchDistancePx(int misses) const;
  // The association gate of one track for one detection (the mode's distance, Mahalanobis and
  // area tests; fragment ownership aside).
  bool InGate(const Track& t, const Detection& d) const;
  // shown and probability of the warning decision (collision is DecideWarning's).
  WarningTests EvaluateWarningTests(const Track& t, double probability) const;
  // Confirmed or coasting, and detected often enough lately (track.show_window_frames).
  bool Shown(const Track& t) const;
  // Frames of the show window: track.show_window_frames, fewer while the track is younger (0 when
  // the window is off).
  int ShowFrames(const Track& t) const;

  // One measurement of a frame: a detection of TrackerInput::detections (or a fragment group of
  // them), or a candidate of a secondary channel (today the weak candidates) that a track took.
  struct Measurement {
    Detection det;         // current-frame pixels
    int input_index = -1;  // the input detection reported (a group's largest piece); -1: weak
    int owner = -1;        // the only track that may take it (a fragment group's owner), or -1
    bool weak = false;     // secondary: updates the Kalman box, no evidence of approach
    bool tbd = false;      // weak, from the track-before-detect channel
    double tbd_statistic = std::numeric_limits<double>::quiet_NaN();  // its statistic, if given
    bool taken = false;  // a track holds it (association, re-birth or a weak take)
  };
  // One live track's state within a frame, aligned with tracks_.
  struct Slot {
    cv::Rect2d pred_px;   // the box predicted by Carry (current-frame pixels)
    bool claims = false;  // confirmed or coasting before association: it claims fragments
    int meas = -1;        // index into FrameWork::meas of its measurement, -1 = missed
  };
  // The working state of one Step.
  struct FrameWork {
    std::vector<Measurement> meas;  // the strong ones [0, strong_count), then secondary ones
    size_t strong_count = 0;
    std::vector<Slot> slots;
    TrackFrame out;           // reports in the order they were made (sorted by id at the end)
    std::vector<Track> next;  // the tracks alive after this frame
  };
  // What one hit tells the scoring (eqs. 7-8) and the paper's growth rule (Fig. 3).
  struct HitEvidence {
    double delta_d_px = 0;       // centre distance from the track's reference centre (px)
    double delta_d_step_px = 0;  // the same per frame since the previous detection (px/frame)
    double rel_area = 0;         // relative area change per frame (ratio)
    bool growing = false;        // area >= track.min_area_growth per frame x the last area
  };
  // The warning decision on one track in one frame.
  struct WarningVerdict {
    WarningTests tests;  // every test's verdict (reported whatever the decision)
    bool warns = false;  // the decision of warning.decision on them
    // warning.decision = collision: the track's estimate (ok false before it has one) and p_warn.
    CollisionEstimate collision;
    double p_warn = std::numeric_limits<double>::quiet_NaN();
  };

  // The steps of Step, in order. Each works on the tracker's tracks and on `w`.
  // The last known frame size (TrackerInput::frame_size_px).
  void TakeFrameSize(const TrackerInput& in);
  // warning.decision = collision: the intrinsics of the known frame size and the camera's
  // orientation carried by in.curr_from_prev (when in.homography_ok).
  void AdvanceCamera(const TrackerInput& in);
  // warning.decision = collision: t's filter moved to in.time_s and fed m's box (a strong
  // measurement; null or weak: none).
  void StepCollision(Track& t, const Measurement* m, const TrackerInput& in) const;
  // Re-birth candidates: forgets those deleted more than track.rebirth_frames ago; the others
  // miss once more.
  void ForgetDead(int frame_index);
  // Carry and predict: one track's box, reference centre and recent boxes
  // into the current frame's pixels (when in.homography_ok), then the Kalman prediction.
  void Carry(Track& t, const TrackerInput& in) const;
  // Carry for the live tracks (after dropping recent boxes older than baseline.frames) and for
  // the re-birth candidates.
  void CarryAll(const TrackerInput& in);
  // Measurements: the input without the tracks' ghosts (TrackFrame::ghosts counts them), as
  // fragment groups when grouping is on; fills w->meas, w->strong_count and w->slots.
  void Measure(const TrackerInput& in, FrameWork* w) const;
  // Association of the live tracks with w->meas (the mode's gates; a fragment group only with
  // its owner): sets each slot's meas and the measurements' taken.
  void Associate(FrameWork* w) const;
  // The Hungarian mode's cost of track t (index track_index) for m: the squared Mahalanobis
  // distance of the centre, kForbiddenCost outside the gate.
  double GatedCost(const Track& t, const Measurement& m, int track_index) const;
  // Re-birth: a measurement left over that only one re-birth candidate gates, and that is that
  // candidate's only gated leftover, continues it (appended to the live tracks, matched).
  void Rebirth(FrameWork* w);
  // Secondary candidates (the seam of a second detection channel): a confirmed or coasting
  // track left without a measurement takes a weak candidate in its gate, pairs in increasing
  // distance from the predicted centre (each at most once); none in a frame with more of them
  // than max_per_frame (0 = no cap). Appended to w->meas as weak (and tbd when `tbd`), with
  // the candidate's entry of `statistics` (parallel to weak_in; may be null).
  void TakeWeak(const std::vector<Detection>* weak_in, const std::vector<double>* statistics,
                int max_per_frame, bool tbd, FrameWork* w) const;
  // Lifecycle on a miss of tracks_[i]: coast, or delete (timed out, or merged into a larger
  // matched track whose grown predicted box holds its own); timed-out ones become re-birth
  // candidates. Reports it and keeps it in w->next when it lives on.
  void Miss(size_t i, const cv::Rect2d& prev_box, const TrackerInput& in, FrameWork* w);
  // True when a larger matched, claiming track's predicted box grown by track.group_margin_rel
  // holds tracks_[i]'s predicted box.
  bool MergedIntoLarger(size_t i, const FrameWork& w) const;
  // A hit of t by w->meas[k]: the growth rule, scoring, Kalman update, lifecycle;
  // reports it and keeps it in w->next (or, reset by the growth rule, frees the measurement).
  void Hit(Track& t, const cv::Rect2d& prev_box, size_t k, const TrackerInput& in, FrameWork* w);
  HitEvidence MeasureHit(const Track& t, const Detection& d) const;
  // Assumption 2: no other strong measurement is closer to t's reference centre than delta_d_px.
  bool NearestTo(const Track& t, size_t k, double delta_d_px, const FrameWork& w) const;
  // Scoring: eq. 7's connection probability and p_obj of this hit added to t's log-likelihood
  // (eq. 8); the probability is its sigmoid (ApproachProbability).
  void Score(Track& t, const HitEvidence& e, bool nearest) const;
  // Kalman update with detection d: eq. 10's velocity start on the second consecutive
  // detection, else the filter's update (eq. 9).
  void UpdateKalman(Track& t, const Detection& d) const;
  // Birth: every strong measurement no track holds starts a track.
  void Birth(const TrackerInput& in, FrameWork* w);
  // Warning decision (the seam of a new decision): a track's evidence this frame -> its tests
  // and whether it warns.
  WarningVerdict DecideWarning(const Track& t) const;
  // Warning and report: a confirmed track that a measurement m hit takes the decision (a first
  // warning is recorded in w->out.new_warning_ids); a tentative or deleted one does not warn; a
  // coasting one keeps its state. Appends t's report to w->out.tracks.
  void Finish(Track& t, bool had_prev, const cv::Rect2d& prev_box, const Measurement* m,
              const TrackerInput& in, FrameWork* w) const;
  // The report of t: m its measurement this frame (null: none); v this frame's warning verdict
  // (its tests and, when ok, the collision estimate).
  TrackReport Report(const Track& t, const WarningVerdict& v, bool had_prev,
                     const cv::Rect2d& prev_box, const Measurement* m) const;

  Params params_;
  std::vector<Track> tracks_;
  // Tracks deleted for missing detections within the last track.rebirth_frames frames, still
  // carried and predicted, candidates for re-birth (empty when rebirth_frames = 0).
  std::vector<Track> dead_;
  int next_id_ = 1;
  cv::Size frame_size_;  // the last known TrackerInput::frame_size_px
  // warning.decision = collision: intrinsics of camera_size_ (collision.hfov_deg) and the
  // camera's orientation since the first frame.
  cv::Size camera_size_;
  cv::Matx33d camera_k_ = cv::Matx33d::eye();
  CameraOrientation orientation_;
};

}  // namespace aw
