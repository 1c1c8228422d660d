// The one sequence runner: frames in order from a source -> frame stage -> detection stage ->
// tracker (optional) -> one immutable FrameResult per frame, built complete (detection, `tracks`)
// and only then published to the observer together with its frames.csv row. `aerowatch detect` and
// `track`, the report, the sweep and the GUI's background pass all run their clips through it.
//
// Two ways to drive it, with the same per-frame code:
// - Run(): three stages overlap on three threads: the source is called on a decode thread
//   (always from that one thread, in index order, at most a few frames ahead), the frame stage
//   (Pipeline::BeginFrame) on a second thread one frame ahead, and the detection stage, the
//   tracker and the observer on the calling thread. Results and their order are exactly
//   those of a sequential loop over Step().
// - Step(): one frame on the calling thread (a driver that interleaves other work: the GUI).
//
// Cancellable: Options::stop is read before each frame; once set, the run ends after the frame
// being delivered (stopped() is true; the frames delivered so far are the run's output).
// Checkpointable: every Options::checkpoint_every_frames frames the state after that frame
// (features stage and tracker) is kept, so a driver can replay from it (checkpoints()).
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>

#include "core/pipeline/detect_io.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/track/tracker.hpp"

namespace aw {

// One decoded frame: CV_8UC1 (or BGR, converted), presentation time, and whether decoding
// failed (then gray is empty and the frame is flagged).
struct DecodedFrame {
  cv::Mat gray;
  double time_s = 0;
  bool decode_error = false;
  double decode_ms = 0;
};

// Fills `frame` with frame `index` and returns true, false at the end of the stream. May throw
// aw::Error when the input breaks (Run rethrows it after delivering every frame decoded before).
// A frame's gray buffer must stay valid and unchanged while the caller holds it (a few frames
// are held ahead).
using FrameSource = std::function<bool(int index, DecodedFrame* frame)>;

// The state after frame `frame_index`: restoring `pipeline` (its gray released: decode that
// frame again) and copying `tracker` continues the sequence at frame_index + 1.
struct SequenceCheckpoint {
  int frame_index = -1;
  Pipeline::Checkpoint pipeline;
  std::shared_ptr<const Tracker> tracker;  // null when the runner does not track
};

class SequenceRunner {
 public:
  struct Options {
    bool track = true;                        // run the tracker on the detection stage's detections
    int first_frame = 0;                      // index of the first frame the source gives
    int checkpoint_every_frames = 0;          // 0 = keep no checkpoints
    const std::atomic<bool>* stop = nullptr;  // set (by a signal handler, a UI) to stop
    bool tbd_maps = false;  // results carry the tbd channel's grids (Pipeline::SetKeepTbdMaps)
  };
  // Each published frame: its result (tracks slot filled when tracking) and its frames.csv row
  // (detect columns, decode_ms set), in frame order on the calling thread.
  using Observer = std::function<void(const FrameResultPtr& r, const FrameRow& row)>;

  SequenceRunner(const Params& params, Options options);

  // Runs the source to its end (true) or until stopped (false). On an error (aw::Error) the
  // frames before it have been delivered; the error is rethrown.
  bool Run(const FrameSource& source, const Observer& on_frame);
  // Frame next_frame() from `frame`, on the calling thread; `row` (may be null) gets its row.
  FrameResultPtr Step(const DecodedFrame& frame, FrameRow* row = nullptr);

  // Restarts the sequence stages (a new tracker) under `params`, whose frame stage (features,
  // homography, baseline, tbd) must equal the runner's: the frame-stage state is kept. detect.*
  // may differ (the detection stage carries nothing from frame to frame): Step() uses the new
  // one. Then Resequence() the frames so far (their detections under `params`), in order, and
  // continue with Step().
  void RestartSequence(const Params& params);
  // The sequence stages on a frame-local result published by this runner before (its images
  // may be released; frame_size_px: its frame's size, empty for a decode error): a copy with
  // new tracks.
  FrameResultPtr Resequence(const FrameResult& frame_local, cv::Size frame_size_px);

  int next_frame() const { return next_; }
  bool stopped() const { return stopped_; }
  const std::map<int, SequenceCheckpoint>& checkpoints() const { return checkpoints_; }
  const Params& params() const { return pipeline_.params(); }

 private:
  // The frame stage of frame `index` (and its pipeline checkpoint when one is due).
  std::shared_ptr<FrameResult> Begin(int index, const DecodedFrame& frame,
                                     std::unique_ptr<Pipeline::Checkpoint>* checkpoint);
  // The tracker on `r` (not published yet).
  void Sequence(FrameResult* r, cv::Size frame_size_px);
  // The rest of the frame on the calling thread: detection, the tracker; publishes.
  FrameResultPtr Finish(std::shared_ptr<FrameResult> r, double decode_ms,
                        std::unique_ptr<Pipeline::Checkpoint> checkpoint, FrameRow* row);

  Options options_;
  Pipeline pipeline_;
  Tracker tracker_;
  int next_ = 0;
  bool stopped_ = false;
  std::map<int, SequenceCheckpoint> checkpoints_;
};

}  // namespace aw
