#include "ui/frame_source.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <thread>

#include "core/common/error.hpp"
#include "core/pipeline/pipeline.hpp"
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
// features 0, homography 1, baseline 2, tbd 3, detect 4, then the sequence stages on detection
// lists (the tracking stages 5..), video last (changes no result). tbd.* is a frame-stage key:
// the channel integrates over frames, so a change reruns the frame stage.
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
// The frame-local stages (frame and detection stage), and the sequence stages after them.
std::string LocalKey(const Params& p) {
  return StageKey(p, 0, kDetectStage);
}
std::string SequenceKey(const Params& p) {
  return StageKey(p, kDetectStage + 1, kVideoStage - 1);
}
// Every stage whose parameters change a result of the whole-clip pass (all but video.*).
std::string PassKey(const Params& p) {
  return LocalKey(p) + SequenceKey(p);
}

// A published result without its images (kept for a replay of the sequence stages).
std::shared_ptr<const FrameResult> WithoutImages(const FrameResult& r) {
  auto s = std::make_shared<FrameResult>();
  s->frame_index = r.frame_index;
  s->time_s = r.time_s;
  s->homography = r.homography;
  s->homography.inlier_mask.clear();
  s->detection.detections = r.detection.detections;
  s->detection.weak_detections = r.detection.weak_detections;
  s->detection.threshold_used = r.detection.threshold_used;
  s->detection.ran = r.detection.ran;
  s->tbd = r.tbd;
  s->tbd.response_gl = cv::Mat();  // grids are images too: the kept frame stage holds them
  s->tbd.statistic_map = cv::Mat();
  s->decode_error = r.decode_error;
  return s;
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
// Background: one pass of the sequence runner over the clip (core/pipeline/sequence_runner.hpp,
// the code `aerowatch track` runs, driven frame by frame with Step), keeping the small per-frame
// output (frames.csv row, tracker output) and the runner's features
// checkpoint every N frames (~2.4 KB each, instead of every frame). It also keeps each frame's
// frame-stage output (gray frame, baseline, features, homography; no detection images) while
// they fit in video.cache_mb (a bound of their own, beside the decoded-frame cache's). Each change
// recomputes only from the first stage it affects:
// - features.*, homography.*, baseline.*: the pass restarts from frame 0 (decoding again);
// - detect.*: the detection stage reruns over the kept frame-stage outputs (Pipeline::Redetect,
//   no decoding, no features), then the sequence stages (a restart from frame 0 when the kept
//   outputs did not fit the budget);
// - the sequence stages only (track.* and the other stages after detect): they replay
//   in the runner over the kept frame-local results (detections and homographies).
// A replay with the detection stage goes in slices of at most kReplaySlice_ms per call, so the
// foreground is served between them (the sequence stages alone replay in one call), then the
// pass goes on from where it was. Either way a finished pass is `aerowatch track`
// with those parameters. The features
// checkpoints outlive a change that leaves the frame stage's parameters as they are (the
// frame stage's state does not depend on the later stages).
class PipelineProcessor : public FrameProcessor {
 public:
  PipelineProcessor(const std::string& path, const Params& params)
      : path_(path),
        random_(path, RandomOptions(params)),
        seq_(path, SequentialOptions(params)),
        stage_budget_bytes_(static_cast<std::int64_t>(params.video.cache_mb) << 20),
        checkpoint_every_(std::max(1, params.video.checkpoint_every_frames)) {
    const VideoInfo& v = random_.info();
    info_.frame_count = static_cast<int>(v.frame_count);
    info_.fps = v.fps > 0 ? v.fps : 30.0;
    info_.width_px = v.width_px;
    info_.height_px = v.height_px;
    if (info_.frame_count <= 0) throw Error(ExitCode::kInputError, path + ": no video frames");
    fg_.SetKeepTbdMaps(true);  // the viewport's tbd layers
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
    if (!base && incremental_.load() && runner_ && k < pass_next_ &&
        pass_[static_cast<size_t>(k)].stage && FrameKey(runner_->params()) == fkey) {
      // The pass's frame-stage output of frame k: exact, only the detection stage to run.
      base = fg_.Redetect(*pass_[static_cast<size_t>(k)].stage, params.detect);
      approx = false;
      Remember(base, fkey, dkey, false);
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
    // Tracks, when the background pass has this frame under these parameters (a sequence
    // stage: only the pass's replay knows them).
    if (pass_key_ == PassKey(params) && k < replay_next_ && pass_[static_cast<size_t>(k)].tracks) {
      const PassFrame& pf = pass_[static_cast<size_t>(k)];
      auto with_tracks = std::make_shared<FrameResult>(*base);
      with_tracks->tracks = pf.tracks;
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
    const std::string pkey = PassKey(params);
    const std::string lkey = LocalKey(params);
    const bool frame_stage_same = runner_ && FrameKey(runner_->params()) == fkey;
    // Frames whose kept frame-local result is not under lkey need the detection stage again.
    bool redetect_needed = false;
    if (pkey != pass_key_ && frame_stage_same)
      for (int k = 0; k < pass_next_ && !redetect_needed; ++k)
        redetect_needed = pass_[static_cast<size_t>(k)].local_key != lkey;
    if (pkey != pass_key_ && frame_stage_same &&
        (!redetect_needed || (incremental_.load() && stage_complete_))) {
      // Same frame stage: rerun the detection stage where needed and the sequence stages over
      // the kept frames (in slices, below).
      runner_->RestartSequence(params);
      tracks_.clear();
      export_.reset();
      for (int k = 0; k < pass_next_; ++k) {
        PassFrame& pf = pass_[static_cast<size_t>(k)];
        pf.tracks = nullptr;
        pf.summary.stale = true;
      }
      replay_next_ = 0;
      replay_redetects_ = redetect_needed;
      pass_key_ = pkey;
      pass_local_key_ = lkey;
    } else if (pkey != pass_key_) {
      // A new pass from frame 0 under the new parameters.
      SequenceRunner::Options o;
      o.track = true;
      o.checkpoint_every_frames = checkpoint_every_;
      // The tbd layers of a frame the pass has reached show the pass's own (exact) grids.
      o.tbd_maps = true;
      runner_ = std::make_unique<SequenceRunner>(params, std::move(o));
      ++full_passes_;
      seq_.Rewind(0);
      pass_next_ = 0;
      replay_next_ = 0;
      pass_.assign(static_cast<size_t>(info_.frame_count), PassFrame{});
      stage_bytes_ = 0;
      stage_complete_ = true;
      tracks_.clear();
      export_.reset();
      pass_key_ = pkey;
      pass_local_key_ = lkey;
      pass_end_ = info_.frame_count;
      if (fkey != pass_frame_key_) {
        checkpoints_.clear();
        has_state_.assign(static_cast<size_t>(info_.frame_count), false);
        pass_state_next_ = 0;
        pass_frame_key_ = fkey;
      }
    }
    if (replay_next_ < pass_next_) {
      Replay(params);
      Publish();
      if (replay_next_ < pass_next_) return true;
    }
    if (pass_next_ >= pass_end_) return false;
    Frame f;
    FrameRow row;
    for (int i = 0; i < max_frames && pass_next_ < pass_end_; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!seq_.Next(&f)) {
        pass_end_ = pass_next_;  // the stream ended early
        break;
      }
      DecodedFrame d;
      d.gray = f.gray;
      d.time_s = f.time_s;
      d.decode_error = f.corrupt;
      d.decode_ms = MsSince(t0);
      const int k = pass_next_;
      const FrameResultPtr r = runner_->Step(d, &row);
      PassFrame& pf = pass_[static_cast<size_t>(k)];
      pf.row = row;
      pf.local = WithoutImages(*r);
      pf.local_key = pass_local_key_;
      pf.size_px = r->gray.size();
      KeepFrameStage(*r, &pf);
      Record(k, *r, &pf);
      if (k >= pass_state_next_) {
        has_state_[static_cast<size_t>(k)] = !r->decode_error;
        const auto c = runner_->checkpoints().find(k);
        if (c != runner_->checkpoints().end()) checkpoints_[k] = c->second.pipeline;
        pass_state_next_ = k + 1;
      }
      ++pass_next_;
      replay_next_ = pass_next_;
    }
    Publish();
    return pass_next_ < pass_end_;
  }

  std::shared_ptr<const ClipHistory> History() const override { return history_; }
  void SetIncrementalReplay(bool on) override { incremental_.store(on); }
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
    double time_s = 0;
    FrameRow row;                              // frames.csv row as `aerowatch track` writes it
    std::shared_ptr<const FrameResult> local;  // the frame-local result without images
    std::string local_key;                     // LocalKey of the parameters `local` was made with
    // The frame-stage output (gray, baseline, features, homography; detection empty), or null
    // (not kept: over the budget, or a decode error).
    std::shared_ptr<const FrameResult> stage;
    cv::Size size_px;  // the frame's size (empty: decode error)
    FrameSummary summary;
    std::shared_ptr<const TrackFrame> tracks;
  };

  // The replay after a change that kept the frame stage: frames replay_next_.. in order, the
  // detection stage again where the kept result is under other detect.* values, then the
  // sequence stages, for at most kReplaySlice_ms.
  void Replay(const Params& params) {
    const auto t0 = std::chrono::steady_clock::now();
    // The sequence stages alone are cheap (a fraction of a millisecond a frame): in one go.
    while (replay_next_ < pass_next_ && (!replay_redetects_ || MsSince(t0) < kReplaySlice_ms)) {
      // A batch: the detection stage where needed on two threads (frames alternating), then
      // the sequence stages in frame order.
      const int begin = replay_next_;
      const int end = std::min(pass_next_, begin + kReplayBatch);
      std::array<FrameResultPtr, kReplayBatch> redone;
      const auto detect = [&](Pipeline* p, int first) {
        for (int k = begin + first; k < end; k += 2) {
          const PassFrame& pf = pass_[static_cast<size_t>(k)];
          if (pf.local_key != pass_local_key_ && pf.stage)
            redone[static_cast<size_t>(k - begin)] = p->Redetect(*pf.stage, params.detect);
        }
      };
      std::thread helper(detect, &replay_helper_, 1);
      detect(&replay_, 0);
      helper.join();
      for (int k = begin; k < end; ++k) {
        PassFrame& pf = pass_[static_cast<size_t>(k)];
        if (const FrameResultPtr& local = redone[static_cast<size_t>(k - begin)]) {
          const FrameResultPtr r = runner_->Resequence(*local, pf.size_px);
          const double decode_ms = pf.row.timings.decode_ms;
          pf.row = SummarizeFrame(*r);
          pf.row.timings.decode_ms = decode_ms;
          pf.local = WithoutImages(*r);
          Record(k, *r, &pf);
        } else {
          // Unchanged detections (or a decode error: nothing to detect).
          const FrameResultPtr r = runner_->Resequence(*pf.local, pf.size_px);
          pf.row.detections = static_cast<int>(r->detection.detections.size());
          Record(k, *r, &pf);
        }
        pf.local_key = pass_local_key_;
      }
      replay_next_ = end;
    }
  }

  // Keeps frame k's frame-stage output for a later detect.* replay while the budget allows;
  // once a frame does not fit, none is kept (a detect.* change then restarts the pass).
  void KeepFrameStage(const FrameResult& r, PassFrame* pf) {
    if (!stage_complete_ || r.decode_error) return;
    const auto bytes = static_cast<std::int64_t>(
        r.gray.total() * r.gray.elemSize() + r.baseline.low_texture.total() +
        r.tbd.response_gl.total() * r.tbd.response_gl.elemSize() +
        r.tbd.statistic_map.total() * r.tbd.statistic_map.elemSize());
    if (stage_bytes_ + bytes > stage_budget_bytes_) {
      stage_complete_ = false;
      for (PassFrame& p : pass_) p.stage = nullptr;
      stage_bytes_ = 0;
      return;
    }
    auto s = std::make_shared<FrameResult>(r);
    s->detection = DetectionFrame{};
    s->tracks = nullptr;
    pf->stage = std::move(s);
    stage_bytes_ += bytes;
  }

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
  // re-seeded baseline.frames before k (so frame k still has its full baseline).
  bool PositionBefore(int k, const std::string& fkey) {
    fg_.Reset();
    if (k == 0) return true;
    const int ring_frames = std::max(1, fg_.params().baseline.RingFrames());
    if (pass_frame_key_ == fkey && k - 1 < pass_state_next_) {
      // Back to the nearest frame j <= k-1 whose state the pass knows: a checkpoint at least
      // baseline.frames back (the older base's with ghost suppression, so the replay refills the
      // baseline ring), or a decode error (a sequential run restarts after it); then frames
      // j+1..k-1 again.
      int j = k - 1;
      for (; j >= 0; --j) {
        if (!has_state_[static_cast<size_t>(j)]) {
          (void)fg_.ProcessDecodeError(j, random_.Read(j).time_s);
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
    // Ahead of the background pass: seed the features baseline.frames before k and track them to
    // k-1 (approximate until the pass gets here).
    for (int i = std::max(0, k - ring_frames); i <= k - 1; ++i) (void)ProcessOne(&fg_, i);
    return false;
  }

  // Frame k's sequence-stage output from the runner's result r.
  void Record(int k, const FrameResult& r, PassFrame* pf) {
    pf->time_s = r.time_s;
    pf->tracks = r.tracks;
    pf->summary.computed = true;
    pf->summary.decode_error = r.decode_error;
    pf->summary.no_homography =
        k > 0 && !r.homography.ok && r.homography.status != HomographyStatus::kNotComputed;
    pf->summary.detections = static_cast<int>(r.detection.detections.size());
    pf->summary.warning = r.tracks && r.tracks->warnings > 0;
    if (r.tracks)
      for (const TrackReport& t : r.tracks->tracks) AddToTrackSummary(t, k, &tracks_[t.id]);
  }

  void Publish() {
    auto h = std::make_shared<ClipHistory>();
    h->frames_done = replay_next_;
    h->full_passes = full_passes_;
    h->frame_count = pass_end_;
    h->frames.reserve(pass_.size());
    for (const PassFrame& pf : pass_) h->frames.push_back(pf.summary);
    h->tracks.reserve(tracks_.size());
    for (const auto& [id, t] : tracks_) h->tracks.push_back(t);
    if (replay_next_ >= pass_end_) {
      if (!export_) {
        auto e = std::make_shared<TrackExport>();
        e->recorder.events.video = path_;
        e->recorder.events.fps = random_.info().fps;
        e->frames.reserve(static_cast<size_t>(pass_end_));
        e->track_frames.reserve(static_cast<size_t>(pass_end_));
        for (int k = 0; k < pass_end_; ++k) {
          const PassFrame& pf = pass_[static_cast<size_t>(k)];
          e->frames.push_back(pf.row);
          e->track_frames.push_back(pf.tracks);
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

  std::unique_ptr<SequenceRunner> runner_;  // the pass under pass_key_
  std::string pass_key_;                    // PassKey of the pass's parameters
  std::string pass_local_key_;              // LocalKey of the pass's parameters
  std::string pass_frame_key_;              // FrameKey of the kept features states
  int pass_next_ = 0;                       // next frame of the pass
  // Frames 0..replay_next_-1 carry the sequence stages under pass_key_ (< pass_next_ while a
  // replay after a change is under way).
  int replay_next_ = 0;
  Pipeline replay_, replay_helper_;      // the detection stage of the replay, on two threads
  std::atomic<bool> incremental_{true};  // detect.* replays over kept frame-stage outputs
  std::int64_t stage_bytes_ = 0;         // bytes of the kept frame-stage outputs
  // video.cache_mb: the kept frame-stage outputs have a bound of their own, as large as the
  // decoded-frame cache's (a 640x512 clip of 300 frames takes ~100 MB of gray frames).
  const std::int64_t stage_budget_bytes_;
  bool stage_complete_ = true;  // every frame of the pass so far has its frame stage kept
  int full_passes_ = 0;         // ClipHistory::full_passes
  static constexpr double kReplaySlice_ms = 40;
  bool replay_redetects_ = false;         // the replay under way reruns the detection stage
  static constexpr int kReplayBatch = 8;  // frames per batch of the replay
  int pass_state_next_ = 0;  // frames 0..pass_state_next_-1 have their features state known
  int pass_end_ = 0;
  std::vector<PassFrame> pass_;
  std::vector<bool> has_state_;  // per frame: the features stage ran (no decode error)
  const int checkpoint_every_;   // video.checkpoint_every_frames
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
  if (std::isfinite(t.p_warn)) s->p_warn.emplace_back(k, static_cast<float>(t.p_warn));
  if (std::isfinite(t.tbd_statistic))
    s->tbd_statistic.emplace_back(k, static_cast<float>(t.tbd_statistic));
}

std::unique_ptr<FrameProcessor> OpenClip(const std::string& path, const Params& params) {
  return std::make_unique<PipelineProcessor>(path, params);
}
std::unique_ptr<FrameProcessor> OpenClip(const std::string& path) {
  return OpenClip(path, Params{});
}

}  // namespace aw::ui
