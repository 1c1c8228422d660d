#include "core/pipeline/batch.hpp"

#include <cstdio>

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

std::string AssumedFpsNote(const std::string& video, double fps) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", fps);
  return video + ": no frame rate in the file; assuming " + buf + " fps for time_s";
}

void RunBatch(const FrameSource& source, Pipeline* pipeline, BatchOutput* out,
              const std::function<void(const FrameResultPtr&)>& on_frame) {
  DecodedFrame frame;
  for (int index = static_cast<int>(out->frames.size());; ++index) {
    frame.decode_error = false;
    frame.decode_ms = 0;
    if (!source(index, &frame)) break;
    FrameResultPtr r = frame.decode_error || frame.gray.empty()
                           ? pipeline->ProcessDecodeError(index, frame.time_s)
                           : pipeline->Process(index, frame.time_s, frame.gray);
    FrameRow row = SummarizeFrame(*r);
    row.timings.decode_ms = frame.decode_ms;
    out->frames.push_back(row);
    for (const Detection& d : r->detection.detections) out->detections.push_back({index, d});
    if (on_frame) on_frame(r);
  }
}

}  // namespace aw
