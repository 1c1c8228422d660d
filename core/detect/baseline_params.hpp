// Parameters of the temporal baseline (issue 3, beyond the paper): which earlier frame the
// detection stage differences the current frame against. The paper differences consecutive
// frames (1). A target on a collision course holds its bearing and moves well under a pixel
// per frame against the ground, so its frame-to-frame difference is buried in the noise; the
// difference against frame t-N (warped through the chained homographies) holds N frames of its
// motion.
//
// A stage of its own, between homography and detect, because the base frame is chosen while
// the frames stream in (Pipeline::BeginFrame keeps a ring of the last N frames): changing it
// needs the ring refilled, so it belongs to the frame-stage parameters (the GUI reruns the
// frame stage for it, never a cached-result redetect).
#pragma once

#include <string>
#include <vector>

#include "core/types/param_desc.hpp"

namespace aw {

struct BaselineParams {
  // Frame t is differenced against frame t - frames (1 = the paper: the previous frame; 3 lets a
  // target that holds its bearing move three frames' worth between the two images). When
  // a homography in the chain is not usable, or fewer frames are kept (start of the clip,
  // after a decode error or a seek), the longest usable baseline below it is taken and the
  // result says so (BaselineFrame::frames < requested).
  int frames = 3;
  // Warm-up (beyond the paper): a frame whose usable chain is too short for the full baseline
  // (`frames`) gets no baseline: the first frames
  // of the clip, the frames after a break of the chain (a frame without homography, a decode
  // error, a seek). The detection stage does not run on it, as on a frame without homography
  // (the homography fallback's 1-frame difference still does). Off: the longest usable
  // baseline below `frames` is taken; then while the ring refills the baseline
  // lengthens frame by frame and a moving object's blob (joined to its ghost, N frames of motion
  // away) lengthens with it, which the collision filter reads as an approach. No effect
  // with frames = 1.
  bool require_full_chain = true;
  // Frames the ring must keep (= frames).
  int RingFrames() const { return frames; }

  static constexpr int kMaxFrames = 16;
  static constexpr const char* kStage = "baseline";
  static const std::vector<FieldDesc<BaselineParams>>& Fields();
  bool Check(std::vector<std::string>* errors) const;
};

}  // namespace aw
