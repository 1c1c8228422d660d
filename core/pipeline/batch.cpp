#include "core/pipeline/batch.hpp"

namespace aw {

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
