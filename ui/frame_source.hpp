// Where the tool's frames and per-frame results come from. The worker (ui/session.hpp) owns one
// FrameProcessor and calls it off the UI thread only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/params/params.hpp"
#include "core/pipeline/batch.hpp"
#include "core/run/track_run.hpp"
#include "core/track/track_frame.hpp"
#include "core/types/frame_result.hpp"

namespace aw::ui {

struct ClipInfo {
  int frame_count = 0;
  double fps = 30.0;
  int width_px = 0;
  int height_px = 0;
};

// Per-frame marks for the timeline strip. Small; kept for the whole clip.
struct FrameSummary {
  bool computed = false;
  bool stale = false;  // computed with parameters other than the current ones
  bool no_homography = false;
  bool decode_error = false;
  bool warning = false;  // a track was above the warning threshold
  int detections = 0;
};

// One track over the whole clip (tracks table, probability plot).
struct TrackSummary {
  int id = 0;
  int first_frame = 0;  // 0-based
  int last_frame = 0;
  double max_probability = 0;
  double last_probability = 0;
  double area_growth = 1;  // last / first detection area
  double ttc_s = 0;        // last known time to collision (NaN when unknown)
  int first_warning_frame = -1;
  std::vector<std::pair<int, float>> probability;  // (frame, probability) per frame alive
  // (frame, p_warn) on the frames with a collision estimate (warning.decision = collision): the
  // probability that decision compares with collision.p_star.
  std::vector<std::pair<int, float>> p_warn;
  // (frame, statistic) on the frames a track-before-detect candidate held the track
  // (TrackReport::tbd_statistic).
  std::vector<std::pair<int, float>> tbd_statistic;
  // The series the warning decision of `decision` thresholds: probability (paper) or p_warn.
  const std::vector<std::pair<int, float>>& DecisionSeries(WarningDecision decision) const {
    return decision == WarningDecision::kPaper ? probability : p_warn;
  }
};

// The threshold the warning decision of `params` compares TrackSummary::DecisionSeries with:
// warning.probability_threshold (paper) or collision.p_star (collision).
inline double DecisionThreshold(const Params& params) {
  return params.warning.decision == WarningDecision::kPaper ? params.warning.probability_threshold
                                                            : params.collision.p_star;
}

// What `aerowatch track` writes, as recorded by a finished whole-clip pass (core/run/track_run:
// WriteTrackOutputs(dir, frames, recorder) writes tracks.csv, events.json, frames.csv).
struct TrackExport {
  std::vector<FrameRow> frames;
  TrackRecorder recorder;
  // Per frame (0-based), the tracker's output the pass published for it (shared with the pass,
  // not copied; null for a frame without one). Pinned as A, they are what the split A/B view
  // draws: a pinned pass keeps one pass's tracker outputs alive, no more.
  std::vector<std::shared_ptr<const TrackFrame>> track_frames;
};

// The whole-clip pass: every frame's marks and every track, as far as it has got.
struct ClipHistory {
  int frames_done = 0;  // frames 0..frames_done-1 are in
  int frame_count = 0;
  std::vector<FrameSummary> frames;
  std::vector<TrackSummary> tracks;  // by id
  std::uint64_t params_version = 0;  // set by the Session: the parameters it was made with
  // Passes started from frame 0 so far (decoding and the frame stage again); a change that
  // keeps the frame stage replays the later stages instead and leaves it as it is.
  int full_passes = 0;
  // Set once the pass has gone through the whole clip (null while it runs).
  std::shared_ptr<const TrackExport> track_export;
};

// Adds frame k's report of one track to that track's whole-clip summary (`*s` starts
// value-initialised; id 0 = not seen yet).
void AddToTrackSummary(const TrackReport& t, int k, TrackSummary* s);

// Computes the result of frame k for a parameter set. Called from one worker thread at a time;
// may keep caches (decoded frames, per-stage results) between calls.
class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  virtual ClipInfo Info() const = 0;
  // Result for 0-based frame k under `params`. Throws aw::Error on bad input.
  virtual FrameResultPtr Compute(int k, const Params& params) = 0;
  // Background work over the whole clip (tracking, timeline marks) under `params`, at most
  // `max_frames` frames per call; restarts by itself when parameters it depends on changed.
  // True while work remains.
  virtual bool Background(const Params& /*params*/, int /*max_frames*/) { return false; }
  // Snapshot of the background pass (null for processors without one).
  virtual std::shared_ptr<const ClipHistory> History() const { return nullptr; }
  // Frame k in colour (CV_8UC3 BGR), or empty when the source has none. Called after Compute(k).
  virtual cv::Mat ColorFrame(int /*k*/) { return {}; }
  // Whether the result the last Compute() returned is approximate: its frame stage did not start
  // from the state a sequential run has at frame k-1 (a far seek before the background pass got
  // there re-seeds the features at k-1). Such a result is recomputed exactly once
  // ExactPossible(k) holds.
  virtual bool LastComputeApproximate() const { return false; }
  virtual bool ExactPossible(int /*k*/, const Params& /*params*/) const { return true; }
  // Decoded frames the processor keeps for random access (scrubbing) and their pixel bytes;
  // bounded by the video.* parameters it was opened with. Same thread as Compute.
  virtual std::pair<std::int64_t, std::int64_t> DecodedCacheUse() const { return {0, 0}; }
  // Whether a detect.* change reruns only the detection stage over the background pass's kept
  // frame-stage outputs (on, the default) or restarts the pass from frame 0 (off: the bench's
  // reference). Results are the same either way. Any thread.
  virtual void SetIncrementalReplay(bool /*on*/) {}
};

// Opens a clip for the tool: the pipeline over the clip's frames, decoding with
// ToSourceOptions(params.video) (colour frames too). Throws aw::Error(kInputError) naming the path.
std::unique_ptr<FrameProcessor> OpenClip(const std::string& path, const Params& params);
std::unique_ptr<FrameProcessor> OpenClip(const std::string& path);  // default parameters

}  // namespace aw::ui
