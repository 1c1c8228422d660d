// Where the tool's frames and per-frame results come from. The worker (ui/session.hpp) owns one
// FrameProcessor and calls it off the UI thread only.
#pragma once

#include <memory>
#include <string>

#include "core/params/params.hpp"
#include "core/pipeline/frame_result.hpp"

namespace aw::ui {

struct ClipInfo {
  int frame_count = 0;
  double fps = 30.0;
  int width_px = 0;
  int height_px = 0;
};

// Computes the result of frame k for a parameter set. Called from one worker thread at a time;
// may keep caches (decoded frames, per-stage results) between calls.
class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  virtual ClipInfo Info() const = 0;
  // Result for 0-based frame k under `params`. Throws aw::Error on bad input.
  virtual FrameResultPtr Compute(int k, const Params& params) = 0;
};

// Opens a clip for the tool: the pipeline over the clip's frames. Throws aw::Error(kInputError)
// naming the path.
std::unique_ptr<FrameProcessor> OpenClip(const std::string& path);

}  // namespace aw::ui
