// The temporal-support stage over a detection run already in memory (a `detect` folder read by
// ReadDetectRun, written with support off): for `track --from-detect` and
// `eval-detect --apply-support`.
#pragma once

#include <vector>

#include "core/pipeline/detect_io.hpp"
#include "core/support/support_params.hpp"

namespace aw {

// Replaces *detections (frame-ordered raw detections) by the ones temporal support confirms,
// and sets each frame's raw_detections / detections counts accordingly.
void ApplyTemporalSupport(const SupportParams& support, std::vector<FrameRow>* frames,
                          std::vector<DetectionRow>* detections);

}  // namespace aw
