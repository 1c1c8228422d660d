// Parameters of the temporal-support stage (core/support/temporal_support.hpp): a sequence stage
// on the detection lists between the frame-local detection stage and the tracker.
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

struct SupportParams {
  // Off (the paper): every detection of the detection stage is reported and tracked. On: only
  // detections confirmed by earlier frames are (the raw list stays available for the views).
  bool enabled = false;
  // N: the window is the current frame and the window_frames - 1 frames before it.
  int window_frames = 3;
  // M: a detection is confirmed when it has a hit in at least this many frames of the window
  // (its own frame counts as one), i.e. min_hits - 1 earlier frames held a detection at its
  // camera-motion-compensated position.
  int min_hits = 2;
  // Match gate between a detection and an earlier detection carried into the current frame by
  // the chained curr_from_prev homographies: centroid distance (current-frame px) at most
  // radius_px x gap_frames + size_slack x the larger side of the two boxes (px).
  double radius_px = 2.0;
  double size_slack = 0.5;

  static constexpr const char* kStage = "support";
  static const std::vector<FieldDesc<SupportParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
