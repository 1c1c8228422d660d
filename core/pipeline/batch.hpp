// Batch driver over the sequence runner (core/pipeline/sequence_runner.hpp) without the tracker:
// reads frames in order, runs the Pipeline on each, hands each frame's small row to BatchOutput
// (kept for the whole clip, or streamed to a sink) and each FrameResult to an optional observer.
// The source must not share state with the observer.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/pipeline/detect_io.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/pipeline/sequence_runner.hpp"

namespace aw {

// Where RunBatch puts each frame's row. Without a sink the rows of the whole clip are kept in the
// vectors; with one, each row goes to the sink (frame order, on the calling thread, before the
// observer sees that frame's result) and the vectors stay empty, so memory does not grow with
// the clip (the writers stream the rows into their files).
struct BatchOutput {
  std::vector<FrameRow> frames;
  std::vector<DetectionRow> detections;       // DetectionFrame::detections
  std::vector<DetectionRow> weak_detections;  // DetectionFrame::weak_detections
  std::vector<DetectionRow> tbd_detections;   // TbdFrame::detections (empty when tbd is off)
  std::function<void(const FrameRow& row, const FrameResult& r)> sink;
  long long frames_done = 0;  // rows produced so far, either way
  void Add(const FrameRow& row, const FrameResult& r);
};

// The one-line error for a truncated input whose frames up to the cut were processed:
// "VIDEO: the file is truncated: stopped after frame N [of the D it declares]; results for
// frames 1-N written" (frames 1-based as in the files).
std::string TruncatedMessage(const std::string& video, long long frames_done,
                             long long declared_frames);

// The one-line error for a run stopped by a signal after N frames: "VIDEO: interrupted by SIGNAL:
// stopped after frame N; results for frames 1-N written" (exit code as a truncated input's).
std::string InterruptedMessage(const std::string& video, const std::string& signal,
                               long long frames_done);

// The note printed when the input has no frame rate: "VIDEO: no frame rate in the file;
// assuming F fps for time_s".
std::string AssumedFpsNote(const std::string& video, double fps);

// Runs the pipeline over the whole source (the sequence runner, with `pipeline`'s parameters):
// the rows and BatchOutput::detections hold each frame's detections. `on_frame` (may be empty)
// sees every result. Frames are numbered from out->frames_done on. With `stop`, ends early once it
// is set; returns false then.
bool RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame = {},
              const std::atomic<bool>* stop = nullptr);

}  // namespace aw
