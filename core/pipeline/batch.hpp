// Batch driver: reads frames in order, runs the Pipeline on each, hands each frame's small row
// to BatchOutput (kept for the whole clip, or streamed to a sink) and each FrameResult to an
// optional observer.
// Three stages overlap on three threads: the source is called on a decode thread (always from
// that one thread, in index order, at most a few frames ahead of the observer), the frame
// stage (Pipeline::BeginFrame) runs on a second thread one frame ahead, and the detection
// stage (Pipeline::FinishFrame) and the observer run on the calling thread. The source must
// not share state with the observer; results and their order are exactly those of a
// sequential loop over Pipeline::Process.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/pipeline/detect_io.hpp"
#include "core/pipeline/pipeline.hpp"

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
// aw::Error when the input breaks (RunBatch rethrows it after processing every frame decoded
// before; the rows produced so far stay in the output). A frame's gray buffer must stay valid
// and unchanged while the caller holds it (a few frames are held ahead).
using FrameSource = std::function<bool(int index, DecodedFrame* frame)>;

// Where RunBatch puts each frame's row. Without a sink the rows of the whole clip are kept in the
// vectors; with one, each row goes to the sink (frame order, on the calling thread, before the
// observer sees that frame's result) and the vectors stay empty, so memory does not grow with
// the clip (the writers stream the rows into their files).
struct BatchOutput {
  std::vector<FrameRow> frames;
  std::vector<DetectionRow> detections;       // confirmed (FrameResult::confirmed_detections)
  std::vector<DetectionRow> weak_detections;  // DetectionFrame::weak_detections
  std::function<void(const FrameRow& row, const FrameResult& r)> sink;
  long long frames_done = 0;  // rows produced so far, either way
  void Add(const FrameRow& row, const FrameResult& r);
};

// The one-line error for a truncated input whose frames up to the cut were processed:
// "VIDEO: the file is truncated: stopped after frame N [of the D it declares]; results for
// frames 1-N written" (frames 1-based as in the files).
std::string TruncatedMessage(const std::string& video, long long frames_done,
                             long long declared_frames);

// The note printed when the input has no frame rate: "VIDEO: no frame rate in the file;
// assuming F fps for time_s".
std::string AssumedFpsNote(const std::string& video, double fps);

// Runs the pipeline over the whole source, then the temporal-support stage
// (core/support/temporal_support.hpp, params().support) on each frame's detections: every
// result's `support` slot is filled, and the rows and BatchOutput::detections hold the
// confirmed detections. `on_frame` (may be empty) sees every result.
void RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame = {});

}  // namespace aw
