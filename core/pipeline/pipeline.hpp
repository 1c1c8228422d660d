// The frame-local pipeline (docs/method.md, "Structure"):
//
//   frame stage     (features, flow, homography, and the    params: features.*, homography.*,
//                    base frame of the temporal baseline)           baseline.*
//   detection stage (warp, difference, mask, blobs)       params: detect.*
//
// Each stage is callable on its own (FrameStage::Run, Detector::Run) with its params and its
// inputs; Pipeline chains them for sequential processing and publishes one immutable
// FrameResult per frame. Redetect() reruns only the detection stage of an existing result (a
// detect.* slider in the GUI), from its cached gray frame and baseline (base frame and
// curr_from_base).
//
// State: the features stage carries state across frames (the feature manager), and so does the
// ring of the last baseline.frames frames the base frame is taken from. Save a
// Checkpoint after frame k and Restore it to continue at frame k+1 after a seek, or Reset() and
// accept that the first frame after the seek only seeds features (it is flagged kNotComputed).
// A restored pipeline keeps only the checkpoint's frame in its ring: with baseline.frames = N,
// frame k's result equals the sequential one when the checkpoint is at frame k-N or earlier
// (the frames after it replayed); a later checkpoint gives a shorter (fallback) baseline.
#pragma once

#include <functional>
#include <memory>

#include <opencv2/core.hpp>

#include "core/detect/baseline.hpp"
#include "core/detect/detector.hpp"
#include "core/detect/texture_mask.hpp"
#include "core/features/feature_tracker.hpp"
#include "core/homography/homography.hpp"
#include "core/homography/photometric_refine.hpp"
#include "core/params/params.hpp"
#include "core/tbd/tbd.hpp"
#include "core/types/frame_result.hpp"

namespace aw {

// Features + flow + homography for one frame, given the tracker's state at the previous frame.
class FrameStage {
 public:
  void Run(const cv::Mat& gray, const FeatureParams& fp, const HomographyParams& hp,
           FeatureFrame* features, HomographyResult* homography, StageTimings* timings);
  void Reset() { tracker_.Reset(); }
  FeatureTracker::Checkpoint Save() const { return tracker_.Save(); }
  void Restore(const FeatureTracker::Checkpoint& c, const FeatureParams& fp) {
    tracker_.Restore(c, fp);
  }
  const FeatureTracker& tracker() const { return tracker_; }

 private:
  // Direct alignment of the two frames' pyramid levels (homography.photometric_*).
  void Refine(cv::Size image, const HomographyParams& hp, HomographyResult* h);
  FeatureTracker tracker_;
  HomographyEstimator estimator_;
  PhotometricRefiner refiner_;
};

class Pipeline {
 public:
  explicit Pipeline(const Params& params = Params{})
      : params_(params), baseline_(params.baseline) {}

  // Whether each result's TbdFrame carries the channel's response and statistic grids
  // (response_gl, statistic_map) when tbd.enabled: for views. Off by default (two grid
  // allocations a frame that writers do not read).
  void SetKeepTbdMaps(bool on) { keep_tbd_maps_ = on; }
  // Changing features.*, homography.* or baseline.* takes effect from the next frame; the
  // tracker state and the newest kept frames are kept (call Reset() for a clean restart).
  void SetParams(const Params& params) {
    params_ = params;
    baseline_.SetFrames(params.baseline);
  }
  const Params& params() const { return params_; }

  // Processes the next frame of a sequence (CV_8UC1; other types are converted). Frames must
  // come in order; a gap in frame_index resets the features stage first.
  FrameResultPtr Process(int frame_index, double time_s, const cv::Mat& gray);
  // Process() in two halves, for a driver that overlaps frames (SequenceRunner): BeginFrame runs
  // the frame stage (features, flow, homography; all of the cross-frame state) and returns a
  // result whose detection stage has not run; FinishFrame runs the detection stage on it, and
  // then the track-before-detect channel when tbd.enabled (FrameResult::tbd; its integration
  // state is FinishFrame's own: it restarts after a gap in frame_index, and a Checkpoint does
  // not hold it).
  // Process(i, t, g) == FinishFrame(BeginFrame(i, t, g)). BeginFrame of later frames may run
  // on one thread while FinishFrame of earlier ones runs on another (each half touches only
  // its own state), but each half must be called in frame order, and params must not change
  // meanwhile. FinishFrame leaves a decode-error result as it is.
  std::shared_ptr<FrameResult> BeginFrame(int frame_index, double time_s, const cv::Mat& gray);
  FrameResultPtr FinishFrame(std::shared_ptr<FrameResult> r);
  // Records a frame that could not be decoded (flagged; resets the features stage so the next
  // good frame starts afresh). BeginDecodeError is the same, unpublished, for a driver that
  // fills the result's sequence slots before publishing it (FinishFrame leaves it as it is).
  FrameResultPtr ProcessDecodeError(int frame_index, double time_s);
  std::shared_ptr<FrameResult> BeginDecodeError(int frame_index, double time_s);

  // A copy of `r` whose detection stage is rerun with `detect` (features, homography and
  // baseline kept: a pure function of r.gray, r.baseline and `detect`).
  FrameResultPtr Redetect(const FrameResult& r, const DetectParams& detect);

  void Reset();
  struct Checkpoint {
    int frame_index = -1;  // the last frame processed before the checkpoint
    FeatureTracker::Checkpoint features;
  };
  Checkpoint Save() const;
  void Restore(const Checkpoint& c);

 private:
  Params params_;
  FrameStage frame_stage_;
  Detector detector_;
  BaselineRing baseline_;
  TextureMasker texture_;  // the low-texture mask of homography-fallback frames
  // Track-before-detect channel (FinishFrame's state): the frame it last took, its candidates.
  void RunTbd(FrameResult* r);
  TbdChannel tbd_;
  int tbd_last_index_ = -1;
  bool keep_tbd_maps_ = false;
  std::vector<TbdCandidate> tbd_candidates_;
  int last_index_ = -1;
  cv::Mat prev_gray_;
};

}  // namespace aw
