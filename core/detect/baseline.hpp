// The temporal baseline of the detection stage (issue 3, beyond the paper; parameters in
// core/detect/baseline_params.hpp): a ring of the last N frames with their homographies, from
// which each new frame t gets its base frame t-n and curr_from_base = H(t) x H(t-1) x ... x
// H(t-n+1), where H(i) = curr_from_prev of frame i (frame i-1 pixels -> frame i pixels).
//
// Contract
// - Frames are kept as shared cv::Mat headers (never copied, never written); the ring is sized
//   once per SetFrames() (no per-frame allocation). A kept frame is released once it is more
//   than N frames old.
// - n is the longest baseline <= the requested one for which every homography of the chain is
//   usable (HomographyResult::ok) and the base frame is kept; n < requested is a fallback
//   (with baseline.require_full_chain there is no fallback: n = 0 instead),
//   n = 0 means no baseline (H(t) itself is not usable, or nothing is kept), the frame is then
//   flagged as a frame without a homography is.
// - Requested 1 gives exactly the paper's pair: base = the previous frame, curr_from_base =
//   curr_from_prev (bit for bit).
// - Pipeline::BeginFrame and the GUI's background pass both advance a ring with the same
//   frames and homographies, so both get the same baselines.
//
// How the detection stage uses it (core/detect/detector.hpp): the mask is formed from the
// N-frame difference alone, not combined with the 1-frame one. OR-ing in the 1-frame mask
// would add back its false detections and gain nothing (what moves fast enough for the
// 1-frame difference shows in the N-frame one too); AND-ing would drop exactly the slow
// targets the baseline is for. Brightness compensation is fitted between the warped base and
// the current frame; the adaptive threshold's noise sigma is estimated on the N-frame
// difference itself, so the larger registration error of a chain of N homographies (and
// more parallax) raises its own bar; the fixed threshold applies unchanged. A moving object
// leaves its base-frame position as a second blob (as the 1-frame difference does), now N
// frames of motion away.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "core/detect/baseline_params.hpp"
#include "core/types/frame_result.hpp"

namespace aw {

class BaselineRing {
 public:
  explicit BaselineRing(int frames = 1) { SetFrames(frames); }
  // The ring of `params` (baseline.frames, baseline.require_full_chain).
  explicit BaselineRing(const BaselineParams& params) : BaselineRing(params.frames) {
    full_chain_only_ = params.require_full_chain;
  }
  // The baseline asked for (clamped to 1..BaselineParams::kMaxFrames); keeps the newest kept
  // frames that still fit.
  void SetFrames(int frames);
  void SetFrames(const BaselineParams& params) {
    SetFrames(params.frames);
    full_chain_only_ = params.require_full_chain;
  }
  int frames() const { return requested_; }
  // Forgets every kept frame (a gap, a decode error, a size change).
  void Reset();
  // Keeps `gray` as the newest frame without a usable homography to the one before it (the
  // state after a features-stage checkpoint is restored).
  void Seed(const cv::Mat& gray);
  // Frame t: returns its baseline from the frames kept before it, then keeps it. `homography`
  // is frame t's (curr_from_prev from frame t-1).
  BaselineFrame Advance(const cv::Mat& gray, const HomographyResult& homography);

 private:
  struct Entry {
    cv::Mat gray;
    cv::Matx33d curr_from_prev = cv::Matx33d::eye();  // this frame's homography
    bool homography_ok = false;
  };
  void Push(const cv::Mat& gray, const cv::Matx33d& curr_from_prev, bool ok);
  // The kept frame `back` frames before the newest (0 = the newest); requires back < size_.
  const Entry& Back(int back) const;

  std::vector<Entry> entries_;  // requested_ slots
  int requested_ = 1;
  bool full_chain_only_ = false;  // baseline.require_full_chain
  int newest_ = -1;               // index of the newest kept frame in entries_
  int size_ = 0;                  // frames kept
};

}  // namespace aw
