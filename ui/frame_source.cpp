#include "ui/frame_source.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>

#include "core/common/error.hpp"
#include "core/pipeline/pipeline.hpp"
#include "core/support/temporal_support.hpp"
#include "core/track/tracker.hpp"
#include "core/video/video_params.hpp"
#include "core/video/video_source.hpp"

namespace aw::ui {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The values of every parameter of the stages in [first, last] (pipeline order), as text: equal
// keys mean equal results for those stages.
std::string StageKey(const Params& p, int first, int last) {
  std::string key;
  for (const ParamInfo& info : ParamTable()) {
    if (info.stage_index < first || info.stage_index > last) continue;
    key += FormatParamValue(info, info.get(p));
    key += ';';
  }
  return key;
}
int StageIndex(const char* stage) {
  for (const ParamInfo& info : ParamTable())
    if (info.stage == stage) return info.stage_index;
  return 1000;
}
// features 0, homography 1, baseline 2, detect 3, then the sequence stages on detection lists:
// support 4 (temporal support) and the tracking stages 5.., video last (changes no result).
// baseline.* is a frame-stage key: its base frames come from the ring the frame stage fills, so
// a change reruns the frame stage (never a redetect of a cached result).
const int kDetectStage = StageIndex("detect");
const int kVideoStage = StageIndex("video");
std::string FrameKey(const Params& p) {
  return StageKey(p, 0, kDetectStage - 1);
}
std::string DetectKey(const Params& p) {
  return StageKey(p, kDetectStage, kDetectStage);
}
std::string TrackKey(const Params& p) {
  return StageKey(p, kDetectStage + 1, kVideoStage - 1);
}

// The pipeline over a clip for the tool.
//
// Foreground (Compute): frame k's result. A detect.* change reruns only the detection stage
// from the cached result (Pipeline::Redetect). Otherwise the frame stage continues from frame
// k-1 when that was the last frame computed (stepping, playing); after a seek it restores the
// exact state a sequential run has after frame k-1: the features-stage checkpoint the
// background pass saved at the last frame j <= k-1 with j % video.checkpoint_every_frames == 0
// (the live features and the replenishment back-off; the picture is decoded again), then
// replays frames j+1..k-1, so the result equals the sequential one. With baseline.frames = B
// the checkpoint is the last one at j <= k-B, so the replay refills the baseline ring with the
// frames k-B..k-1 the sequential run has (at most N+B-2 frames replayed). Ahead of the
// background pass it re-seeds the features at frame k-1: that result is flagged approximate and
// recomputed exactly once the pass has got there.
//
// Background: one sequential pass over the clip (pipeline + tracker), keeping the small
// per-frame state (homography, detections, frames.csv row, tracker output) and a features
// checkpoint every N frames (~2.4 KB each, instead of every frame). A support.* or
// track.* change replays only the temporal-support stage and the tracker over the kept inputs
// (the raw detections and homographies; no decoding); a detect.* change
// reruns decoding + the detection stage with the kept homographies (no features, no LK); a
// features.* / homography.* change restarts the pass.
class PipelineProcessor : public FrameProcessor {
 public:
  PipelineProcessor(const std::string& path, const Params& params)
      : path_(path),
        random_(path, RandomOptions(params)),
        seq_(path, SequentialOptions(params)),
        checkpoint_every_(std::max(1, params.video.checkpoint_every_frames)) {
    const VideoInfo& v = random_.info();
    info_.frame_count = static_cast<int>(v.frame_count);
    info_.fps = v.fps > 0 ? v.fps : 30.0;
    info_.width_px = v.width_px;
    info_.height_px = v.height_px;
    if (info_.frame_count <= 0) throw Error(ExitCode::kInputError, path + ": no video frames");
  }

  ClipInfo Info() const override { return info_; }

  FrameResultPtr Compute(int k, const Params& params) override {
    const std::string fkey = FrameKey(params);
    const std::string dkey = DetectKey(params);
    const bool exact_possible = ExactPossible(k, params);
    FrameResultPtr base;
    bool approx = false;
    const Cached* same_frame_stage = nullptr;
    for (const Cached& c : cache_) {
      if (c.result->frame_index != k || c.frame_key != fkey) continue;
      if (c.approximate && exact_possible) continue;  // superseded by the exact result
      if (c.detect_key == dkey) {
        base = c.result;
        approx = c.approximate;
        break;
      }
      if (same_frame_stage == nullptr) same_frame_stage = &c;
    }
    if (!base && same_frame_stage != nullptr && same_frame_stage->result->detection.ran) {
      approx = same_frame_stage->approximate;
      base = fg_.Redetect(*same_frame_stage->result, params.detect);
      Remember(base, fkey, dkey, approx);
    }
    if (!base) {
      fg_.SetParams(params);
      const bool continue_ok =
          fg_last_ == k - 1 && fg_key_ == fkey && !(fg_approximate_ && exact_possible);
      if (continue_ok) {
        approx = fg_approximate_;
      } else {
        approx = !PositionBefore(k, fkey);
      }
      base = ProcessOne(&fg_, k);
      fg_last_ = k;
      fg_key_ = fkey;
      fg_approximate_ = approx;
      Remember(base, fkey, dkey, approx);
    }
    last_approximate_ = approx;
    // Temporal support and tracks, when the background pass has this frame under these
    // parameters (both are sequence stages: only the pass's replay knows them). Otherwise the
    // result has no support slot and shows every raw detection.
    if (pass_frame_key_ == fkey && pass_detect_key_ == dkey &&
        pass_track_key_ == TrackKey(params) && k < pass_next_ &&
        pass_[static_cast<size_t>(k)].tracks) {
      const PassFrame& pf = pass_[static_cast<size_t>(k)];
      auto with_tracks = std::make_shared<FrameResult>(*base);
      with_tracks->tracks = pf.tracks;
      // The flags are parallel to the pass's raw detections, which equal this exact result's.
      if (pf.support && pf.support->hits.size() == base->detection.detections.size())
        with_tracks->support = pf.support;
      return with_tracks;
    }
    return base;
  }

  bool LastComputeApproximate() const override { return last_approximate_; }

  bool ExactPossible(int k, const Params& params) const override {
    return k <= 0 || (pass_frame_key_ == FrameKey(params) && k - 1 < pass_state_next_);
  }

  cv::Mat ColorFrame(int k) override {
    try {
      return random_.Read(k).bgr;  // from the decoded-frame cache after Compute(k)
    } catch (const Error&) {
      return {};
    }
  }

  bool Background(const Params& params, int max_frames) override {
    const std::string fkey = FrameKey(params);
    const std::string dkey = DetectKey(params);
    const std::string tkey = TrackKey(params);
    if (fkey != pass_frame_key_) {
      // Upstream change: a new pass from frame 0.
      pass_pipe_ = Pipeline(params);
      pass_pipe_.Reset();
      pass_tracker_ = Tracker(params);
      pass_support_ = TemporalSupport(params.support);
      seq_.Rewind(0);
      pass_next_ = 0;
      pass_state_next_ = 0;
      pass_.assign(static_cast<size_t>(info_.frame_count), PassFrame{});
      checkpoints_.clear();
      tracks_.clear();
      export_.reset();
      pass_frame_key_ = fkey;
      pass_detect_key_ = dkey;
      pass_track_key_ = tkey;
      pass_end_ = info_.frame_count;
    } else if (dkey != pass_detect_key_) {
      // Detection changed: rerun decoding + detection over the kept homographies.
      pass_pipe_.SetParams(params);
      pass_tracker_ = Tracker(params);
      pass_support_ = TemporalSupport(params.support);
      seq_.Rewind(0);
      pass_next_ = 0;
      redetect_ring_ = BaselineRing(params.baseline);
      tracks_.clear();
      export_.reset();
      pass_detect_key_ = dkey;
      pass_track_key_ = tkey;
    } else if (tkey != pass_track_key_) {
      // Only temporal support or tracking changed: replay both over the kept inputs.
      pass_tracker_ = Tracker(params);
      pass_support_ = TemporalSupport(params.support);
      tracks_.clear();
      export_.reset();
      for (int k = 0; k < pass_next_; ++k) StepTracker(k);
      pass_track_key_ = tkey;
      Publish();
    }
    if (pass_next_ >= pass_end_) return false;
    Frame f;
    for (int i = 0; i < max_frames && pass_next_ < pass_end_; ++i) {
      if (!seq_.Next(&f)) {
        pass_end_ = pass_next_;  // the stream ended early
        break;
      }
      const int k = pass_next_;
      PassFrame& pf = pass_[static_cast<size_t>(k)];
      const bool bad = f.gray.empty() || f.corrupt;  // as `aerowatch track` (core/pipeline/batch)
      if (k < pass_state_next_) {
        // The frame stage of this frame is kept: only the detection stage reruns, against the
        // baseline a ring of the last baseline.frames grays gives (the sequential run's).
        BaselineFrame base;
        if (bad)
          redetect_ring_.Reset();  // as the pipeline after a decode error
        else
          base = redetect_ring_.Advance(f.gray, pf.homography);
        if (bad || !base.usable()) {
          pf.detections.clear();
          pf.weak_detections.clear();
          pf.row.detections = 0;
          if (!bad) pf.row.threshold = 0;
        } else {
          FrameResult in;
          in.frame_index = k;
          in.time_s = pf.time_s;
          in.gray = f.gray;
          in.homography = pf.homography;
          in.baseline = base;
          FrameResultPtr r = pass_pipe_.Redetect(in, params.detect);
          pf.detections = r->detection.detections;
          pf.weak_detections = r->detection.weak_detections;
          pf.row.detections = static_cast<int>(pf.detections.size());
          pf.row.threshold = r->detection.threshold_used;
          pf.row.timings.warp_ms = r->timings.warp_ms;
          pf.row.timings.difference_ms = r->timings.difference_ms;
          pf.row.timings.threshold_ms = r->timings.threshold_ms;
          pf.row.timings.morphology_ms = r->timings.morphology_ms;
          pf.row.timings.blobs_ms = r->timings.blobs_ms;
        }
      } else {
        FrameResultPtr r = bad ? pass_pipe_.ProcessDecodeError(k, f.time_s)
                               : pass_pipe_.Process(k, f.time_s, f.gray);
        pf.detections = r->detection.detections;
        pf.weak_detections = r->detection.weak_detections;
        pf.homography = r->homography;
        pf.time_s = r->time_s;
        pf.row = SummarizeFrame(*r);
        pf.has_state = !r->decode_error;
        if (pf.has_state && k % checkpoint_every_ == 0) {
          Pipeline::Checkpoint c = pass_pipe_.Save();
          c.features.gray.release();  // decoded again on restore
          checkpoints_[k] = std::move(c);
        }
        pass_state_next_ = k + 1;
      }
      pf.summary.computed = true;
      pf.summary.decode_error = bad;
      pf.summary.no_homography =
          k > 0 && !pf.homography.ok && pf.homography.status != HomographyStatus::kNotComputed;
      pf.summary.detections = static_cast<int>(pf.detections.size());
      StepTracker(k);
      ++pass_next_;
    }
    Publish();
    return pass_next_ < pass_end_;
  }

  std::shared_ptr<const ClipHistory> History() const override { return history_; }
  std::pair<std::int64_t, std::int64_t> DecodedCacheUse() const override {
    return {random_.CachedFrames(), random_.CachedBytes()};
  }

 private:
  static VideoSourceOptions RandomOptions(const Params& params) {
    VideoSourceOptions o = ToSourceOptions(params.video);
    o.bgr = true;          // the colour frame for the viewport
    o.decode_threads = 1;  // random access: decode-ahead would decode frames nobody asked for
    return o;
  }
  static VideoSourceOptions SequentialOptions(const Params& params) {
    VideoSourceOptions o = ToSourceOptions(params.video);
    o.cache_frames = 2;  // sequential: the cache only holds the frames being worked on
    o.cache_bytes = 64LL << 20;
    return o;
  }

  struct Cached {
    FrameResultPtr result;
    std::string frame_key, detect_key;
    bool approximate = false;
  };
  struct PassFrame {
    std::vector<Detection> detections;
    std::vector<Detection> weak_detections;  // DetectionFrame::weak_detections
    HomographyResult homography;
    double time_s = 0;
    FrameRow row;            // frames.csv row as `aerowatch track` writes it
    bool has_state = false;  // the features stage ran (no decode error)
    FrameSummary summary;
    std::shared_ptr<const SupportFrame> support;  // flags parallel to `detections`
    std::shared_ptr<const TrackFrame> tracks;
  };

  void Remember(const FrameResultPtr& r, const std::string& fkey, const std::string& dkey,
                bool approximate) {
    cache_.push_front(Cached{r, fkey, dkey, approximate});
    while (cache_.size() > 8) cache_.pop_back();
  }

  FrameResultPtr ProcessOne(Pipeline* pipe, int k) {
    const auto t0 = std::chrono::steady_clock::now();
    Frame f = random_.Read(k);
    const double decode_ms = MsSince(t0);
    FrameResultPtr r = f.gray.empty() || f.corrupt ? pipe->ProcessDecodeError(k, f.time_s)
                                                   : pipe->Process(k, f.time_s, f.gray);
    auto timed = std::make_shared<FrameResult>(*r);
    timed->timings.decode_ms = decode_ms;
    timed->decode_error = timed->decode_error || f.corrupt;
    return timed;
  }

  // Leaves fg_ in the state after frame k-1 (reset for k = 0). True when that state is the one
  // a sequential run has (then frame k's result is exact), false when the features were
  // re-seeded at k-1.
  bool PositionBefore(int k, const std::string& fkey) {
    fg_.Reset();
    if (k == 0) return true;
    if (pass_frame_key_ == fkey && k - 1 < pass_state_next_) {
      // Back to the nearest frame j <= k-1 whose state the pass knows: a checkpoint at least
      // baseline.frames back (the older base's with ghost suppression, so the replay refills the
      // baseline ring), or a decode error (a sequential run restarts after it); then frames
      // j+1..k-1 again.
      const int ring_frames = std::max(1, fg_.params().baseline.RingFrames());
      int j = k - 1;
      for (; j >= 0; --j) {
        if (!pass_[static_cast<size_t>(j)].has_state) {
          (void)fg_.ProcessDecodeError(j, pass_[static_cast<size_t>(j)].time_s);
          break;
        }
        const auto it = j <= k - ring_frames ? checkpoints_.find(j) : checkpoints_.end();
        if (it != checkpoints_.end()) {
          Pipeline::Checkpoint c = it->second;
          c.features.gray = random_.Read(j).gray;  // shared, read-only
          fg_.Restore(c);
          break;
        }
      }
      for (int i = j + 1; i <= k - 1; ++i) (void)ProcessOne(&fg_, i);
      return true;
    }
    // Ahead of the background pass: seed the features at k-1 (approximate until it gets here).
    (void)ProcessOne(&fg_, k - 1);
    return false;
  }

  // The sequence stages of frame k: temporal support on its raw detections, then the tracker
  // on the confirmed ones (as RunBatch + RunTrackOnFrames do in `aerowatch track`).
  void StepTracker(int k) {
    PassFrame& pf = pass_[static_cast<size_t>(k)];
    auto support = std::make_shared<const SupportFrame>(
        pass_support_.Step(pf.detections, pf.homography.curr_from_prev, pf.homography.ok));
    pf.support = support;
    pf.row.detections = static_cast<int>(support->confirmed_detections.size());
    pf.row.raw_detections = static_cast<int>(pf.detections.size());
    pf.summary.detections = pf.row.detections;
    TrackerInput in;
    in.frame_index = k;
    in.time_s = pf.time_s;
    in.detections = &support->confirmed_detections;
    in.weak_detections = &pf.weak_detections;
    in.curr_from_prev = pf.homography.curr_from_prev;
    in.homography_ok = pf.homography.ok;
    in.frame_size_px = {info_.width_px, info_.height_px};
    auto tf = std::make_shared<TrackFrame>(pass_tracker_.Step(in));
    pf.summary.warning = tf->warnings > 0;
    for (const TrackReport& t : tf->tracks) AddToTrackSummary(t, k, &tracks_[t.id]);
    pf.tracks = std::move(tf);
  }

  void Publish() {
    auto h = std::make_shared<ClipHistory>();
    h->frames_done = pass_next_;
    h->frame_count = pass_end_;
    h->frames.reserve(pass_.size());
    for (const PassFrame& pf : pass_) h->frames.push_back(pf.summary);
    h->tracks.reserve(tracks_.size());
    for (const auto& [id, t] : tracks_) h->tracks.push_back(t);
    if (pass_next_ >= pass_end_) {
      if (!export_) {
        auto e = std::make_shared<TrackExport>();
        e->recorder.events.video = path_;
        e->recorder.events.fps = random_.info().fps;
        e->frames.reserve(static_cast<size_t>(pass_end_));
        for (int k = 0; k < pass_end_; ++k) {
          const PassFrame& pf = pass_[static_cast<size_t>(k)];
          e->frames.push_back(pf.row);
          if (pf.tracks) e->recorder.Add(*pf.tracks);
          e->recorder.events.frames = k + 1;
        }
        export_ = std::move(e);
      }
      h->track_export = export_;
    }
    history_ = std::move(h);
  }

  std::string path_;
  VideoSource random_;  // random access for the foreground
  VideoSource seq_;     // sequential decoding for the background pass
  ClipInfo info_;

  Pipeline fg_;
  int fg_last_ = -1;
  std::string fg_key_;
  bool fg_approximate_ = false;
  bool last_approximate_ = false;
  std::deque<Cached> cache_;

  Pipeline pass_pipe_;
  TemporalSupport pass_support_;
  Tracker pass_tracker_;
  std::string pass_frame_key_, pass_detect_key_, pass_track_key_;
  int pass_next_ = 0;        // next frame of the pass (detections, tracks)
  int pass_state_next_ = 0;  // frames 0..pass_state_next_-1 have their frame stage kept
  int pass_end_ = 0;
  BaselineRing redetect_ring_;  // the detection rerun's base frames (as Pipeline's ring)
  std::vector<PassFrame> pass_;
  const int checkpoint_every_;                       // video.checkpoint_every_frames
  std::map<int, Pipeline::Checkpoint> checkpoints_;  // frame -> features state after it
  std::map<int, TrackSummary> tracks_;
  std::shared_ptr<const TrackExport> export_;
  std::shared_ptr<const ClipHistory> history_;
};

}  // namespace

void AddToTrackSummary(const TrackReport& t, int k, TrackSummary* s) {
  if (s->id == 0) {
    s->id = t.id;
    s->first_frame = t.first_frame;
  }
  s->last_frame = k;
  s->last_probability = t.probability;
  s->max_probability = std::max(s->max_probability, t.probability);
  s->area_growth = t.area_growth;
  s->ttc_s = t.ttc_s;
  if (t.first_warning_frame >= 0 && s->first_warning_frame < 0)
    s->first_warning_frame = t.first_warning_frame;
  s->probability.emplace_back(k, static_cast<float>(t.probability));
}

std::unique_ptr<FrameProcessor> OpenClip(const std::string& path, const Params& params) {
  return std::make_unique<PipelineProcessor>(path, params);
}
std::unique_ptr<FrameProcessor> OpenClip(const std::string& path) {
  return OpenClip(path, Params{});
}

}  // namespace aw::ui
