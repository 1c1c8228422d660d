#include "core/pipeline/batch.hpp"

#include <cstdio>
#include <functional>
#include <memory>

namespace aw {

std::string TruncatedMessage(const std::string& video, long long frames_done,
                             long long declared_frames) {
  std::string msg =
      video + ": the file is truncated: stopped after frame " + std::to_string(frames_done);
  if (declared_frames > frames_done)
    msg += " of the " + std::to_string(declared_frames) + " it declares";
  msg += "; results for frames 1-" + std::to_string(frames_done) + " written";
  return msg;
}

std::string InterruptedMessage(const std::string& video, const std::string& signal,
                               long long frames_done) {
  return video + ": interrupted by " + (signal.empty() ? std::string("a signal") : signal) +
         ": stopped after frame " + std::to_string(frames_done) + "; results for frames 1-" +
         std::to_string(frames_done) + " written";
}

std::string AssumedFpsNote(const std::string& video, double fps) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", fps);
  return video + ": no frame rate in the file; assuming " + buf + " fps for time_s";
}

void BatchOutput::Add(const FrameRow& row, const FrameResult& r) {
  ++frames_done;
  if (sink) {
    sink(row, r);
    return;
  }
  frames.push_back(row);
  for (const Detection& d : r.detection.detections) detections.push_back({row.frame_index, d});
  for (const Detection& d : r.detection.weak_detections)
    weak_detections.push_back({row.frame_index, d});
  for (const Detection& d : r.tbd.detections) tbd_detections.push_back({row.frame_index, d});
}

bool RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame,
              const std::atomic<bool>* stop) {
  SequenceRunner::Options options;
  options.track = false;
  options.first_frame = static_cast<int>(out->frames_done);
  options.stop = stop;
  SequenceRunner runner(pipeline->params(), std::move(options));
  return runner.Run(source, [&](const FrameResultPtr& r, const FrameRow& row) {
    out->Add(row, *r);
    if (on_frame) on_frame(r);
  });
}

}  // namespace aw
