#include "core/pipeline/apply_support.hpp"

#include "core/support/temporal_support.hpp"

namespace aw {

void ApplyTemporalSupport(const SupportParams& support, std::vector<FrameRow>* frames,
                          std::vector<DetectionRow>* detections) {
  TemporalSupport stage(support);
  std::vector<DetectionRow> confirmed;
  std::vector<Detection> raw;
  size_t di = 0;
  for (FrameRow& f : *frames) {
    raw.clear();
    while (di < detections->size() && (*detections)[di].frame_index < f.frame_index) ++di;
    while (di < detections->size() && (*detections)[di].frame_index == f.frame_index)
      raw.push_back((*detections)[di++].det);
    const SupportFrame sf = stage.Step(raw, f.curr_from_prev, f.homography_ok);
    for (const Detection& d : sf.confirmed_detections) confirmed.push_back({f.frame_index, d});
    f.raw_detections = static_cast<int>(raw.size());
    f.detections = static_cast<int>(sf.confirmed_detections.size());
  }
  detections->swap(confirmed);
}

}  // namespace aw
