#include "ui/frame_source.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>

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
constexpr int kDetectStage = 2;  // features 0, homography 1, detect 2, tracking stages 3..
std::string FrameKey(const Params& p) {
  return StageKey(p, 0, kDetectStage - 1);
}
std::string DetectKey(const Params& p) {
  return StageKey(p, kDetectStage, kDetectStage);
}
std::string TrackKey(const Params& p) {
  return StageKey(p, kDetectStage + 1, 1000);
}

// The pipeline over a clip for the tool.
//
// Foreground (Compute): frame k's result. A detect.* change reruns only the detection stage
// from the cached result (Pipeline::Redetect). Otherwise the frame stage continues from frame
// k-1 when that was the last frame computed (stepping, playing), else from the nearest
// checkpoint of the background pass (at most kMaxReplay frames of LK), else it re-seeds the
// features at frame k-1 (said so in the homography reason of frame k-1 only; frame k is real).
//
// Background: one sequential pass over the clip (pipeline + tracker), keeping the small
// per-frame tracker inputs, pipeline checkpoints and the tracks; a track.* change replays only
// the tracker over the kept inputs (no decoding), a change upstream restarts the pass.
class PipelineProcessor : public FrameProcessor {
 public:
  PipelineProcessor(const std::string& path, const VideoParams& video)
      : random_(path, RandomOptions(video)), seq_(path) {
    const VideoInfo& v = random_.info();
    info_.frame_count = static_cast<int>(v.frame_count);
    info_.fps = v.fps > 0 ? v.fps : 30.0;
    info_.width_px = v.width_px;
    info_.height_px = v.height_px;
    if (info_.frame_count <= 0) throw Error(ExitCode::kInputError, path + ": no video frames");
    checkpoint_stride_ = std::max(30, info_.frame_count / 40);
  }

  ClipInfo Info() const override { return info_; }

  FrameResultPtr Compute(int k, const Params& params) override {
    const std::string fkey = FrameKey(params);
    const std::string dkey = DetectKey(params);
    FrameResultPtr base;
    FrameResultPtr same_frame_stage;
    for (const Cached& c : cache_) {
      if (c.result->frame_index != k || c.frame_key != fkey) continue;
      if (c.detect_key == dkey) {
        base = c.result;
        break;
      }
      same_frame_stage = c.result;
    }
    if (!base && same_frame_stage && same_frame_stage->detection.ran) {
      base = fg_.Redetect(*same_frame_stage, params.detect);
      Remember(base, fkey, dkey);
    }
    if (!base) {
      fg_.SetParams(params);
      if (!(fg_last_ == k - 1 && fg_key_ == fkey)) PositionBefore(k, params, fkey);
      base = ProcessOne(&fg_, k);
      fg_last_ = k;
      fg_key_ = fkey;
      Remember(base, fkey, dkey);
    }
    // Tracks, when the background pass has this frame under these parameters.
    if (pass_key_ == fkey + "|" + dkey && pass_track_key_ == TrackKey(params) && k < pass_next_ &&
        pass_[static_cast<size_t>(k)].tracks) {
      auto with_tracks = std::make_shared<FrameResult>(*base);
      with_tracks->tracks = pass_[static_cast<size_t>(k)].tracks;
      return with_tracks;
    }
    return base;
  }

  bool Background(const Params& params, int max_frames) override {
    const std::string key = FrameKey(params) + "|" + DetectKey(params);
    const std::string tkey = TrackKey(params);
    if (key != pass_key_) {
      pass_pipe_ = Pipeline(params);
      pass_pipe_.Reset();
      pass_tracker_ = Tracker(params);
      seq_.Rewind(0);
      pass_next_ = 0;
      pass_.assign(static_cast<size_t>(info_.frame_count), PassFrame{});
      checkpoints_.clear();
      tracks_.clear();
      pass_key_ = key;
      pass_track_key_ = tkey;
      pass_end_ = info_.frame_count;
    } else if (tkey != pass_track_key_) {
      // Only tracking changed: replay the tracker over the kept inputs.
      pass_tracker_ = Tracker(params);
      tracks_.clear();
      for (int k = 0; k < pass_next_; ++k) StepTracker(k);
      pass_track_key_ = tkey;
      Publish();
    }
    if (pass_next_ >= pass_end_) return false;
    Frame f;
    for (int i = 0; i < max_frames && pass_next_ < pass_end_; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!seq_.Next(&f)) {
        pass_end_ = pass_next_;  // the stream ended early
        break;
      }
      const int k = pass_next_;
      FrameResultPtr r = f.gray.empty() ? pass_pipe_.ProcessDecodeError(k, f.time_s)
                                        : pass_pipe_.Process(k, f.time_s, f.gray);
      (void)t0;
      PassFrame& pf = pass_[static_cast<size_t>(k)];
      pf.detections = r->detection.detections;
      pf.curr_from_prev = r->homography.curr_from_prev;
      pf.homography_ok = r->homography.ok;
      pf.time_s = r->time_s;
      pf.summary.computed = true;
      pf.summary.decode_error = r->decode_error || f.corrupt;
      pf.summary.no_homography =
          k > 0 && !r->homography.ok && r->homography.status != HomographyStatus::kNotComputed;
      pf.summary.detections = static_cast<int>(pf.detections.size());
      StepTracker(k);
      if (k % checkpoint_stride_ == checkpoint_stride_ - 1) checkpoints_[k] = pass_pipe_.Save();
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
  static VideoSourceOptions RandomOptions(const VideoParams& video) {
    VideoSourceOptions o = ToSourceOptions(video);
    o.decode_threads = 1;  // random access: seeks would discard the decode-ahead
    return o;
  }

  struct Cached {
    FrameResultPtr result;
    std::string frame_key, detect_key;
  };
  struct PassFrame {
    std::vector<Detection> detections;
    cv::Matx33d curr_from_prev = cv::Matx33d::eye();
    bool homography_ok = false;
    double time_s = 0;
    FrameSummary summary;
    std::shared_ptr<const TrackFrame> tracks;
  };

  void Remember(const FrameResultPtr& r, const std::string& fkey, const std::string& dkey) {
    cache_.push_front(Cached{r, fkey, dkey});
    while (cache_.size() > 8) cache_.pop_back();
  }

  FrameResultPtr ProcessOne(Pipeline* pipe, int k) {
    const auto t0 = std::chrono::steady_clock::now();
    Frame f = random_.Read(k);
    const double decode_ms = MsSince(t0);
    FrameResultPtr r =
        f.gray.empty() ? pipe->ProcessDecodeError(k, f.time_s) : pipe->Process(k, f.time_s, f.gray);
    auto timed = std::make_shared<FrameResult>(*r);
    timed->timings.decode_ms = decode_ms;
    timed->decode_error = timed->decode_error || f.corrupt;
    return timed;
  }

  // Leaves fg_ having processed frame k-1 (or reset for k = 0).
  void PositionBefore(int k, const Params& params, const std::string& fkey) {
    fg_.Reset();
    if (k == 0) return;
    constexpr int kMaxReplay = 45;
    if (pass_key_.rfind(fkey + "|", 0) == 0) {
      auto it = checkpoints_.upper_bound(k - 1);
      if (it != checkpoints_.begin()) {
        --it;
        if (k - 1 - it->first <= kMaxReplay) {
          fg_.Restore(it->second);
          for (int j = it->first + 1; j <= k - 1; ++j) (void)ProcessOne(&fg_, j);
          return;
        }
      }
    }
    (void)params;
    // Far from any checkpoint: seed the features at k-1 (frame k is then fully computed).
    (void)ProcessOne(&fg_, k - 1);
  }

  void StepTracker(int k) {
    PassFrame& pf = pass_[static_cast<size_t>(k)];
    TrackerInput in;
    in.frame_index = k;
    in.time_s = pf.time_s;
    in.detections = &pf.detections;
    in.curr_from_prev = pf.curr_from_prev;
    in.homography_ok = pf.homography_ok;
    auto tf = std::make_shared<TrackFrame>(pass_tracker_.Step(in));
    pf.summary.warning = tf->warnings > 0;
    for (const TrackReport& t : tf->tracks) {
      TrackSummary& s = tracks_[t.id];
      if (s.id == 0) {
        s.id = t.id;
        s.first_frame = t.first_frame;
      }
      s.last_frame = k;
      s.last_probability = t.probability;
      s.max_probability = std::max(s.max_probability, t.probability);
      s.area_growth = t.area_growth;
      s.ttc_s = t.ttc_s;
      if (t.first_warning_frame >= 0 && s.first_warning_frame < 0)
        s.first_warning_frame = t.first_warning_frame;
      s.probability.emplace_back(k, static_cast<float>(t.probability));
    }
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
    history_ = std::move(h);
  }

  VideoSource random_;  // random access for the foreground
  VideoSource seq_;     // sequential decoding for the background pass
  ClipInfo info_;
  int checkpoint_stride_ = 30;

  Pipeline fg_;
  int fg_last_ = -1;
  std::string fg_key_;
  std::deque<Cached> cache_;

  Pipeline pass_pipe_;
  Tracker pass_tracker_;
  std::string pass_key_, pass_track_key_;
  int pass_next_ = 0;
  int pass_end_ = 0;
  std::vector<PassFrame> pass_;
  std::map<int, Pipeline::Checkpoint> checkpoints_;
  std::map<int, TrackSummary> tracks_;
  std::shared_ptr<const ClipHistory> history_;
};

}  // namespace

std::unique_ptr<FrameProcessor> OpenClip(const std::string& path, const VideoParams& video) {
  return std::make_unique<PipelineProcessor>(path, video);
}

}  // namespace aw::ui
