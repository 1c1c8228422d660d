// Temporal support: a sequence stage on detection lists (no images), between the frame-local
// detection stage and the tracker. A detection of frame k is confirmed when detections were
// present at its camera-motion-compensated place in at least support.min_hits of the last
// support.window_frames frames (frame k included).
//
// Contract
// - Input per frame, in frame order: the detection stage's raw detections (current-frame
//   pixels) and the frame's curr_from_prev (previous-frame pixels -> current-frame pixels) with
//   its ok flag.
// - Earlier frames' detections are kept as box centres and larger box sides, carried into each new
//   frame by its curr_from_prev (so after g frames they sit where the chained homographies put
//   them in the current frame).
// - Match rule (centres = bbox centres): a raw detection d of frame k and a carried detection p
// from frame k - g
//   (1 <= g < window_frames) match when |centre(d) - carried centre(p)| <= radius_px x g +
//   size_slack x max(w_d, h_d, w_p, h_p) (px). The radius per frame of gap allows the target's
//   own motion against the ground; the size term allows a fragmented or growing blob's
//   centroid to shift inside its box.
// - hits(d) = 1 + the number of frames k - g of the window holding at least one match.
//   Confirmed iff hits >= min_hits, or always when support.enabled is false (hits are still
//   computed then, for the views).
// - A frame whose homography is not usable (first frame, decode error, flagged) cannot carry the
//   earlier frames into its pixels: the window restarts at that frame (its own detections, if
//   any, are kept for the next frames). Raw detections are what is remembered, confirmed or not.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/support/support_params.hpp"
#include "core/types/detection.hpp"
#include "core/types/frame_result.hpp"

namespace aw {

class TemporalSupport {
 public:
  explicit TemporalSupport(const SupportParams& params = SupportParams{}) : params_(params) {}

  // Forgets every earlier frame (a new sequence, or parameters changed).
  void Reset();
  // The next frame of the sequence; returns its SupportFrame (hits, confirmed flags and the
  // confirmed subset of `raw`).
  SupportFrame Step(const std::vector<Detection>& raw, const cv::Matx33d& curr_from_prev,
                    bool homography_ok);
  // The same for a published frame result: its raw detections and its homography.
  SupportFrame Step(const FrameResult& r) {
    return Step(r.detection.detections, r.homography.curr_from_prev, r.homography.ok);
  }

  const SupportParams& params() const { return params_; }

 private:
  struct Past {
    cv::Point2d centre_px;  // carried into the latest frame's pixels
    double side_px = 0;     // larger side of the box (px, not rescaled)
  };
  SupportParams params_;
  // history_[g - 1]: the detections of frame k - g, carried into frame k (after Step(k)).
  std::vector<std::vector<Past>> history_;
};

}  // namespace aw
