#include "ui/report.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/common/duration_stats.hpp"
#include "core/common/error.hpp"
#include "core/common/file_hash.hpp"
#include "core/common/fs_util.hpp"
#include "core/io/mot_io.hpp"
#include "core/params/params_io.hpp"
#include "core/run/track_run.hpp"
#include "core/track/track_frame.hpp"
#include "core/video/video_source.hpp"
#include "core/video/video_writer.hpp"
#include "ui/report_views.hpp"

namespace aw::ui {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string Base64(const std::vector<unsigned char>& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = bytes[i] << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string HtmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

constexpr int kMaxKeyTracks = 24;      // tracks whose key frames are drawn (warned ones always)
constexpr int kMaxStrips = 24;         // warning stage strips
constexpr int kMaxSheetCells = 240;    // contact sheet cells
constexpr int kNotableMinFrames = 10;  // a track with tracks.csv rows and this long is shown
constexpr int kKeyMaxW = 960, kKeyMaxH = 720;
constexpr int kStripCellW = 400;
constexpr int kSheetCellW = 320;
constexpr int kSheetColumns = 6;
const cv::Size kPlotSize(1200, 320);
const cv::Size kScrubberSize(1200, 84);

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::json Num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// Fits (w, h) into (max_w, max_h) keeping the aspect ratio; never enlarges.
cv::Size FitSize(int w, int h, int max_w, int max_h) {
  const double s = std::min({1.0, static_cast<double>(max_w) / w, static_cast<double>(max_h) / h});
  return {std::max(1, static_cast<int>(std::lround(w * s))),
          std::max(1, static_cast<int>(std::lround(h * s)))};
}
cv::Size FitWidth(int w, int h, int width) {
  return {width, std::max(1, static_cast<int>(std::lround(static_cast<double>(h) * width / w)))};
}

// A caption bar under an image (plain OpenCV text: the page's own captions, not a view).
cv::Mat WithCaption(const cv::Mat& img, const std::string& text) {
  cv::Mat out(img.rows + 22, img.cols, CV_8UC3, cv::Scalar(28, 25, 23));
  img.copyTo(out(cv::Rect(0, 0, img.cols, img.rows)));
  cv::putText(out, text, cv::Point(6, img.rows + 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  return out;
}

struct Image {
  std::string file;   // name inside the report folder
  std::string title;  // caption on the page
  std::vector<unsigned char> png;
  cv::Size size;
};

Image MakeImage(const std::string& file, const std::string& title, const cv::Mat& bgr) {
  Image im;
  im.file = file;
  im.title = title;
  im.size = bgr.size();
  if (!cv::imencode(".png", bgr, im.png))
    throw Error(ExitCode::kFailure, file + ": PNG encoding failed");
  return im;
}

// A track's frames the page will show, held while the track is alive.
struct KeyFrame {
  FrameResultPtr frame;  // with its TrackFrame
  int index = -1;        // 0-based
  double area_px2 = 0;
};
struct TrackKeys {
  KeyFrame first, warning, largest;
  bool shown = false;  // had a tracks.csv row (TrackReport::shown) in some frame
  bool drawn = false;
};

struct TrackRow {  // per notable track, for the page and summary.json
  TrackSummary summary;
  std::vector<std::string> images;  // files of its key frames
  int largest_frame = -1;
  double largest_area_px2 = 0;
};

UiState BaseState(const Params& params, int frame_count, double fps, cv::Size clip) {
  UiState s = DefaultUiState();
  s.params = params;
  s.frame_count = frame_count;
  s.fps = fps > 0 ? fps : 30.0;
  s.width_px = clip.width;
  s.height_px = clip.height;
  return s;
}

void OnlyLayers(UiState* s, std::initializer_list<Layer> on) {
  for (LayerState& l : s->layers) l.visible = false;
  for (Layer l : on) s->layers[static_cast<size_t>(l)].visible = true;
}

class ReportBuilder {
 public:
  ReportBuilder(const ReportOptions& o, const VideoInfo& info, RenderTarget* target)
      : o_(o), info_(info), views_(target), clip_(info.width_px, info.height_px) {
    total_ = info.frame_count;
    every_ = o.every > 0
                 ? o.every
                 : std::max<int>(1, static_cast<int>((std::max<int64_t>(total_, 1) + 23) / 24));
    key_size_ = FitSize(clip_.width, clip_.height, kKeyMaxW, kKeyMaxH);
    strip_size_ = FitWidth(clip_.width, clip_.height, kStripCellW);
    sheet_size_ = FitWidth(clip_.width, clip_.height, kSheetCellW);
    if (!o.gt_dir.empty()) truth_ = LoadClipTruth(o.gt_dir);
  }

  static cv::Size FramebufferFor(const VideoInfo& info, bool video) {
    cv::Size fb(std::max(kPlotSize.width, 2 * kStripCellW + 8), kKeyMaxH + 40);
    if (video) {
      const cv::Size ov = OverlaySize(info);
      fb.width = std::max(fb.width, ov.width);
      fb.height = std::max(fb.height, ov.height + ViewRenderer::kToolbarPx);
    }
    return fb;
  }
  static cv::Size OverlaySize(const VideoInfo& info) {
    cv::Size s = FitSize(info.width_px, info.height_px, 2048, 1280 - ViewRenderer::kToolbarPx);
    return {s.width & ~1, s.height & ~1};  // even: 4:2:0
  }

  void OpenOverlay(const std::string& path) {
    VideoWriterOptions vo;
    vo.fps = info_.fps > 0 ? info_.fps : 30.0;
    vo.crf = 23;
    const cv::Size s = OverlaySize(info_);
    overlay_ = std::make_unique<VideoWriter>(path, s.width, s.height, vo);
  }

  // Every frame of the pass, in order.
  void OnFrame(const FrameResultPtr& r, const TrackFrame& tf) {
    const auto t0 = Clock::now();
    const int k = r->frame_index;
    frames_seen_ = k + 1;
    FrameSummary mark;
    mark.computed = true;
    // As the tool's timeline marks it: frame 0 has nothing to compare with, that is no fault.
    mark.no_homography =
        k > 0 && !r->homography.ok && r->homography.status != HomographyStatus::kNotComputed;
    mark.decode_error = r->decode_error;
    mark.warning = tf.warnings > 0;
    mark.detections = static_cast<int>(r->confirmed_detections().size());
    if (static_cast<int>(history_.frames.size()) <= k)
      history_.frames.resize(static_cast<size_t>(k) + 1);
    history_.frames[static_cast<size_t>(k)] = mark;

    FrameResultPtr with;  // r with this frame's tracks, made only when a page needs it
    auto framed = [&] {
      if (!with) with = WithTracks(r, tf);
      return with;
    };
    for (const TrackReport& t : tf.tracks) {
      AddToTrackSummary(t, k, &tracks_[t.id]);
      if (t.state != TrackState::kDeleted) deleted_at_.erase(t.id);  // alive, or re-born

      TrackKeys& keys = keys_[t.id];
      if (t.shown) keys.shown = true;
      if (!keys.first.frame && t.has_detection) keys.first = {framed(), k, 0};
      if (t.has_detection) {
        const double a = t.detection_box_px.area();
        if (!keys.largest.frame || a > keys.largest.area_px2) keys.largest = {framed(), k, a};
      }
      if (std::find(tf.new_warning_ids.begin(), tf.new_warning_ids.end(), t.id) !=
          tf.new_warning_ids.end())
        keys.warning = {framed(), k, 0};
      if (t.state == TrackState::kDeleted) deleted_at_[t.id] = k;
    }
    // A deleted track may be re-born with its id and history (track.rebirth_frames): its key
    // frames are drawn once that can no longer happen, so each id has one row and one set.
    for (auto it = deleted_at_.begin(); it != deleted_at_.end();) {
      if (k - it->second < o_.params.track.rebirth_frames) {
        ++it;
        continue;
      }
      FinishTrack(it->first);
      it = deleted_at_.erase(it);
    }
    if (!tf.new_warning_ids.empty() && static_cast<int>(strips_.size()) < kMaxStrips)
      DrawStrip(framed(), tf);
    if (k % every_ == 0 && static_cast<int>(sheet_.size()) < kMaxSheetCells)
      DrawSheetCell(framed());
    if (overlay_) DrawOverlayFrame(framed());
    render_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // After the pass: the tracks still alive, the plot and the timeline.
  void Finish() {
    std::vector<int> alive;
    for (const auto& [id, keys] : keys_) alive.push_back(id);
    for (int id : alive) FinishTrack(id);
    history_.frames_done = frames_seen_;
    history_.frame_count = frames_seen_;
    history_.frames.resize(static_cast<size_t>(frames_seen_));
    for (const auto& [id, t] : tracks_) history_.tracks.push_back(t);
    UiState s = BaseState(o_.params, frames_seen_, info_.fps, clip_);
    s.current_frame = 0;
    for (const TrackSummary& t : history_.tracks)
      if (t.first_warning_frame >= 0 &&
          (s.selected_track < 0 || t.first_warning_frame < s.current_frame)) {
        s.selected_track = t.id;
        s.current_frame = t.first_warning_frame;
      }
    plot_ = MakeImage("probability.png",
                      "Approach probability of every track against frame (paper Fig. 8); dashed: "
                      "the warning threshold; white: the first warned track; cursor at its first "
                      "warning",
                      views_.ProbabilityPlot(s, history_, kPlotSize));
    timeline_ = MakeImage("timeline.png",
                          "Timeline: red = warning, cyan = detections, grey = no homography or "
                          "decode error; cursor at the first warning",
                          views_.Scrubber(s, history_, kScrubberSize));
    if (overlay_) overlay_->Close();
  }

  // `tracks` holds the streamed tracks.csv, frames.csv (committed here, with events.json).
  void WriteFiles(const std::string& dir, const TrackRun& run, TrackOutputWriter* tracks,
                  const std::string& sha256, double pass_s, ReportOutcome* out) {
    tracks->Commit(run.recorder.events);
    if (!o_.gt_dir.empty()) {
      out->eval = EvaluateRunDirs(o_.gt_dir, dir);
      out->has_eval = true;
      WriteFileAtomic(dir + "/eval.json", RunEvaluationJson(out->eval));
    }
    if (!sheet_.empty()) sheet_image_ = ComposeSheet();
    std::vector<const Image*> images = {&timeline_, &plot_};
    for (const Image& im : strips_) images.push_back(&im);
    for (const Image& im : key_images_) images.push_back(&im);
    if (sheet_image_) images.push_back(&*sheet_image_);
    for (const Image* im : images)
      WriteFileAtomic(
          dir + "/" + im->file,
          std::string_view(reinterpret_cast<const char*>(im->png.data()), im->png.size()));
    out->frames = static_cast<int>(run.batch.frames_done);
    out->warnings = static_cast<int>(run.recorder.events.warnings.size());
    out->tracks = static_cast<int>(rows_.size());
    out->pass_s = pass_s;
    const std::string summary = SummaryJson(run, sha256, pass_s, *out, images);
    WriteFileAtomic(dir + "/summary.json", summary);
    const std::string html = Html(run, sha256, *out);
    out->index_html = dir + "/index.html";
    out->html_bytes = html.size();
    WriteFileAtomic(out->index_html, html);
  }

 private:
  const std::vector<TruthObject>* TruthAt(int k) const {
    return k >= 0 && k < static_cast<int>(truth_.size()) ? &truth_[static_cast<size_t>(k)]
                                                         : nullptr;
  }

  UiState StateAt(int k) const {
    UiState s =
        BaseState(o_.params, std::max<int>(static_cast<int>(total_), k + 1), info_.fps, clip_);
    s.current_frame = k;
    s.layers[static_cast<size_t>(Layer::kTruth)].visible = !truth_.empty();
    return s;
  }

  bool Notable(int id) const {
    const TrackSummary& s = tracks_.at(id);
    const TrackKeys& k = keys_.at(id);
    return s.first_warning_frame >= 0 ||
           (k.shown && s.last_frame - s.first_frame + 1 >= kNotableMinFrames);
  }

  // The track ended (or the clip did): draw its key frames if it is one the page shows.
  void FinishTrack(int id) {
    auto it = keys_.find(id);
    if (it == keys_.end()) return;
    TrackKeys keys = std::move(it->second);
    const bool notable = Notable(id);
    const bool warned = tracks_.at(id).first_warning_frame >= 0;
    keys_.erase(it);
    if (!notable) return;
    TrackRow row;
    row.summary = tracks_.at(id);
    row.largest_frame = keys.largest.index;
    row.largest_area_px2 = keys.largest.area_px2;
    if (warned || drawn_tracks_ < kMaxKeyTracks) {
      ++drawn_tracks_;
      struct Pick {
        const KeyFrame* key;
        const char* what;
        const char* tag;
      };
      std::vector<int> done;
      for (const Pick& p : {Pick{&keys.first, "first detection", "first"},
                            Pick{&keys.warning, "first warning", "warning"},
                            Pick{&keys.largest, "closest approach (largest box)", "closest"}}) {
        if (!p.key->frame) continue;
        if (std::find(done.begin(), done.end(), p.key->index) != done.end()) continue;
        done.push_back(p.key->index);
        UiState s = StateAt(p.key->index);
        s.selected_track = id;
        s.layers[static_cast<size_t>(Layer::kDifference)] = {true, 0.5f};
        s.layers[static_cast<size_t>(Layer::kMaskRaw)] = {true, 0.35f};
        s.layers[static_cast<size_t>(Layer::kFlow)] = {true, 0.8f};
        const ShownFramePtr shown = MakeShownFrame(p.key->frame, 1, true);
        const cv::Mat img = views_.Viewport(
            s, *shown, cv::Size(key_size_.width, key_size_.height + ViewRenderer::kToolbarPx),
            TruthAt(p.key->index));
        char file[96], title[160];
        std::snprintf(file, sizeof file, "track_%d_%s.png", id, p.tag);
        std::snprintf(title, sizeof title, "Track #%d, %s: frame %d (%.2f s)", id, p.what,
                      p.key->index + 1, p.key->frame->time_s);
        key_images_.push_back(MakeImage(file, title, img));
        row.images.push_back(file);
      }
    }
    rows_.push_back(std::move(row));
  }

  void DrawStrip(const FrameResultPtr& r, const TrackFrame& tf) {
    const int k = r->frame_index;
    // Frame, difference and mask without the tracks (no banner across the cells), the
    // rectangles with them (banner and border as the tool shows them).
    auto bare = std::make_shared<FrameResult>(*r);
    bare->tracks = nullptr;
    const ShownFramePtr plain = MakeShownFrame(bare, 1, true);
    UiState a = StateAt(k);
    OnlyLayers(&a, {});
    a.side_layer = Layer::kDifference;
    cv::Mat frame, diff, unused, mask;
    views_.SideBySide(a, *plain, strip_size_, &frame, &diff);
    a.side_layer = Layer::kMask;
    views_.SideBySide(a, *plain, strip_size_, &unused, &mask);
    UiState b = StateAt(k);
    OnlyLayers(&b, {Layer::kDetections, Layer::kTracks});
    const cv::Mat rects = views_.Canvas(b, *MakeShownFrame(r, 1, false), strip_size_);
    char cap[96];
    std::snprintf(cap, sizeof cap, "frame %d  (%.2f s)", k + 1, r->time_s);
    cv::Mat strip;
    cv::hconcat(
        std::vector<cv::Mat>{WithCaption(frame, cap), WithCaption(diff, "warped difference"),
                             WithCaption(mask, "mask after morphology"),
                             WithCaption(rects, "detections and track rectangles")},
        strip);
    std::string ids;
    for (int id : tf.new_warning_ids) ids += (ids.empty() ? "#" : ", #") + std::to_string(id);
    char file[64], title[200];
    std::snprintf(file, sizeof file, "warning_frame_%d.png", k + 1);
    std::snprintf(title, sizeof title,
                  "First warning of track %s at frame %d (%.2f s): frame, warped difference, "
                  "mask, rectangles",
                  ids.c_str(), k + 1, r->time_s);
    strips_.push_back(MakeImage(file, title, strip));
  }

  void DrawSheetCell(const FrameResultPtr& r) {
    const int k = r->frame_index;
    UiState s = StateAt(k);
    OnlyLayers(&s, {Layer::kDetections, Layer::kTracks});
    const ShownFramePtr shown = MakeShownFrame(r, 1, false);
    const cv::Mat cell = views_.Canvas(s, *shown, sheet_size_);
    char cap[64];
    std::snprintf(cap, sizeof cap, "frame %d  %.2f s", k + 1, r->time_s);
    sheet_.push_back(WithCaption(cell, cap));
  }

  void DrawOverlayFrame(const FrameResultPtr& r) {
    UiState s = StateAt(r->frame_index);
    OnlyLayers(&s, {Layer::kDetections, Layer::kTracks});
    const ShownFramePtr shown = MakeShownFrame(r, 1, false);
    overlay_->Write(views_.Canvas(s, *shown, OverlaySize(info_)), r->time_s);
  }

  Image ComposeSheet() const {
    const int cols = std::min<int>(kSheetColumns, static_cast<int>(sheet_.size()));
    const int rows = (static_cast<int>(sheet_.size()) + cols - 1) / cols;
    const cv::Size cell = sheet_.front().size();
    cv::Mat sheet(rows * (cell.height + 4), cols * (cell.width + 4), CV_8UC3,
                  cv::Scalar(20, 18, 17));
    for (size_t i = 0; i < sheet_.size(); ++i) {
      const int c = static_cast<int>(i) % cols, r = static_cast<int>(i) / cols;
      sheet_[i].copyTo(
          sheet(cv::Rect(c * (cell.width + 4), r * (cell.height + 4), cell.width, cell.height)));
    }
    char title[128];
    std::snprintf(title, sizeof title, "Contact sheet: every %d%s frame with detections and tracks",
                  every_, every_ == 1 ? "st" : "th");
    return MakeImage("contact_sheet.png", title, sheet);
  }

  struct Stage {
    const char* name;
    double (*get)(const StageTimings&);
  };
  static constexpr int kStageCount = 12;
  static const std::array<Stage, kStageCount>& Stages() {
    static const std::array<Stage, kStageCount> kStages = {{
        {"decode", [](const StageTimings& t) { return t.decode_ms; }},
        {"pyramid", [](const StageTimings& t) { return t.pyramid_ms; }},
        {"flow", [](const StageTimings& t) { return t.flow_ms; }},
        {"features", [](const StageTimings& t) { return t.features_ms; }},
        {"homography", [](const StageTimings& t) { return t.homography_ms; }},
        {"warp", [](const StageTimings& t) { return t.warp_ms; }},
        {"difference", [](const StageTimings& t) { return t.difference_ms; }},
        {"threshold", [](const StageTimings& t) { return t.threshold_ms; }},
        {"morphology", [](const StageTimings& t) { return t.morphology_ms; }},
        {"blobs", [](const StageTimings& t) { return t.blobs_ms; }},
        {"frame_stage", [](const StageTimings& t) { return t.FrameStageMs(); }},
        {"detection_stage", [](const StageTimings& t) { return t.DetectionStageMs(); }},
    }};
    return kStages;
  }

 public:
  // Every frame's row (frames.csv), in order: its stage timings.
  void OnRow(const FrameRow& row) {
    for (int i = 0; i < kStageCount; ++i)
      timings_[static_cast<size_t>(i)].Add(Stages()[static_cast<size_t>(i)].get(row.timings));
  }

 private:
  static nlohmann::json TimingStats(const DurationStats& d) {
    nlohmann::json j;
    if (d.count() == 0) return j;
    j["mean_ms"] = d.mean_ms();
    j["median_ms"] = d.Quantile(0.5);
    j["p95_ms"] = d.Quantile(0.95);
    j["max_ms"] = d.max_ms();
    return j;
  }

  // Mean and max exact; median and p95 within 4.7 % (core/common/duration_stats.hpp).
  nlohmann::json Timings() const {
    nlohmann::json j = nlohmann::json::object();
    for (int i = 0; i < kStageCount; ++i)
      j[Stages()[static_cast<size_t>(i)].name] = TimingStats(timings_[static_cast<size_t>(i)]);
    return j;
  }

  std::vector<std::string> ChangedParams() const {
    std::vector<std::string> out;
    const Params defaults;
    for (const ParamInfo& p : ParamTable())
      if (ParamDiffers(p, o_.params, defaults)) out.push_back(p.key);
    return out;
  }

  nlohmann::json TrackJson(const TrackRow& r) const {
    const TrackSummary& t = r.summary;
    nlohmann::json j;
    j["id"] = t.id;
    j["first_frame"] = t.first_frame + 1;
    j["last_frame"] = t.last_frame + 1;
    j["frames"] = t.last_frame - t.first_frame + 1;
    j["max_probability"] = t.max_probability;
    j["last_probability"] = t.last_probability;
    j["area_growth"] = Num(t.area_growth);
    j["ttc_s"] = Num(t.ttc_s);
    j["first_warning_frame"] =
        t.first_warning_frame >= 0 ? nlohmann::json(t.first_warning_frame + 1) : nlohmann::json();
    j["largest_box_frame"] =
        r.largest_frame >= 0 ? nlohmann::json(r.largest_frame + 1) : nlohmann::json();
    j["largest_box_area_px2"] = r.largest_area_px2;
    j["images"] = r.images;
    return j;
  }

  std::string SummaryJson(const TrackRun& run, const std::string& sha256, double pass_s,
                          const ReportOutcome& out, const std::vector<const Image*>& images) const {
    nlohmann::json j;
    j["aerowatch_report"] = 1;
    j["tool"] = "aerowatch";
    j["version"] = AW_VERSION;
    j["input"] = {{"video", o_.video},
                  {"sha256", sha256},
                  {"bytes", static_cast<long long>(fs::file_size(o_.video))},
                  {"width", info_.width_px},
                  {"height", info_.height_px},
                  {"fps", info_.fps},
                  {"frames", out.frames},
                  {"codec", info_.codec}};
    j["params_source"] = o_.params_source;
    j["params"] = ParamsToJson(o_.params);
    j["params_changed"] = ChangedParams();
    const nlohmann::json events = nlohmann::json::parse(FormatEventsJson(run.recorder.events));
    j["warnings"] = events.value("warnings", nlohmann::json::array());
    j["track_count"] = static_cast<int>(tracks_.size());
    nlohmann::json tracks = nlohmann::json::array();
    for (const TrackRow* r : SortedRows()) tracks.push_back(TrackJson(*r));
    j["tracks"] = tracks;
    j["timings"] = Timings();
    j["wall_s"] = {{"pass", pass_s}, {"drawing_in_pass", render_s_}};
    if (out.has_eval) j["eval"] = nlohmann::json::parse(RunEvaluationJson(out.eval));
    nlohmann::json files = {"index.html", "tracks.csv", "events.json", "frames.csv"};
    for (const Image* im : images) files.push_back(im->file);
    if (overlay_) files.push_back("overlay.mp4");
    if (out.has_eval) files.push_back("eval.json");
    j["files"] = files;
    return j.dump(2) + "\n";
  }

  std::vector<const TrackRow*> SortedRows() const {
    std::vector<const TrackRow*> rows;
    for (const TrackRow& r : rows_) rows.push_back(&r);
    std::stable_sort(rows.begin(), rows.end(), [](const TrackRow* a, const TrackRow* b) {
      const int wa = a->summary.first_warning_frame, wb = b->summary.first_warning_frame;
      if ((wa >= 0) != (wb >= 0)) return wa >= 0;
      if (wa >= 0 && wa != wb) return wa < wb;
      return a->summary.first_frame < b->summary.first_frame;
    });
    return rows;
  }

  static std::string Img(const Image& im) {
    return "<figure><img alt=\"" + HtmlEscape(im.file) + "\" width=\"" +
           std::to_string(im.size.width) + "\" src=\"data:image/png;base64," + Base64(im.png) +
           "\"><figcaption>" + HtmlEscape(im.title) + " <span class=\"file\">(" +
           HtmlEscape(im.file) + ")</span></figcaption></figure>\n";
  }

  std::string ParamsHtml() const {
    const Params defaults;
    std::string h =
        "<table class=\"params\"><tr><th>parameter</th><th>value</th><th>default</th>"
        "<th>range</th><th>meaning</th></tr>\n";
    std::string stage;
    for (const ParamInfo& p : ParamTable()) {
      if (p.stage != stage) {
        stage = p.stage;
        h += "<tr class=\"stage\"><td colspan=\"5\">" + HtmlEscape(stage) + "</td></tr>\n";
      }
      const bool changed = ParamDiffers(p, o_.params, defaults);
      std::string range;
      if (p.kind == ParamKind::kChoice) {
        for (std::string_view c : p.choices) range += (range.empty() ? "" : " | ") + std::string(c);
      } else if (p.kind == ParamKind::kBool) {
        range = "true | false";
      } else {
        range = FormatParamValue(p, p.min) + " .. " + FormatParamValue(p, p.max);
      }
      h += std::string("<tr") + (changed ? " class=\"changed\"" : "") + "><td>" +
           HtmlEscape(p.key) + (changed ? " <b>(changed)</b>" : "") + "</td><td>" +
           HtmlEscape(FormatParamValue(p, p.get(o_.params))) + "</td><td>" +
           HtmlEscape(FormatParamValue(p, p.get(defaults))) + "</td><td>" + HtmlEscape(range) +
           "</td><td>" + HtmlEscape(std::string(p.help)) + "</td></tr>\n";
    }
    return h + "</table>\n";
  }

  std::string EvalHtml(const ReportOutcome& out) const {
    const RunEvaluation& e = out.eval;
    std::string h = "<table><tr><th>metric</th><th>value</th></tr>\n";
    auto row = [&](const std::string& k, const std::string& v) {
      h += "<tr><td>" + HtmlEscape(k) + "</td><td>" + HtmlEscape(v) + "</td></tr>\n";
    };
    row("MOTA", Fmt("%.3f", e.mot.mota));
    row("IDF1", Fmt("%.3f", e.mot.idf1));
    row("ID switches", std::to_string(e.mot.id_switches));
    row("ground-truth boxes / matched",
        std::to_string(e.mot.gt_boxes) + " / " + std::to_string(e.mot.matches));
    row("recall (frames with a gt box matched by a track)", Fmt("%.3f", e.real.recall));
    row("false track boxes per frame", Fmt("%.2f", e.real.false_boxes_per_frame));
    row("warned tracks on a ground-truth object / on clutter (none: false)",
        std::to_string(e.real.warnings_on_objects) + " / " +
            std::to_string(e.real.warnings_on_clutter));
    if (e.has_events) {
      const SuiteScore s = ScoreSyntheticRun(e);
      row("approaching objects warned", s.WarnedText());
      row("warning lead time to closest approach (s, shortest)", Fmt("%.2f", s.lead_time_s));
      row("range at that warning (m)", Fmt("%.0f", s.range_at_warning_m));
      row("false warnings", std::to_string(s.false_warnings));
      row("false warnings per minute", Fmt("%.2f", s.false_warnings_per_min));
    }
    return h + "</table>\n";
  }

  std::string Html(const TrackRun& run, const std::string& sha256, const ReportOutcome& out) const {
    const std::string name = fs::path(o_.video).filename().string();
    const std::string title = o_.title.empty() ? name : o_.title;
    std::string h;
    h.reserve(1 << 20);
    h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>aerowatch "
         "report: " +
         HtmlEscape(title) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;background:#16181b;color:#ddd;margin:24px;max-width:1900px}\n"
         "h1,h2{color:#fff}h2{border-bottom:1px solid #444;padding-bottom:4px;margin-top:36px}\n"
         "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #444;padding:3px 8px;"
         "text-align:left;font-size:13px}th{background:#25282c}\n"
         "tr.changed td{background:#4a3a12;color:#fff}tr.stage td{background:#223;color:#9cf;"
         "font-weight:bold}\n"
         "figure{display:inline-block;margin:6px 10px 14px 0;vertical-align:top}"
         "img{max-width:100%;height:auto;border:1px solid #333}\n"
         "figcaption{font-size:13px;color:#bbb;max-width:960px}.file{color:#777}\n"
         ".warn{color:#ff6b5a;font-weight:bold}.ok{color:#7c7}nav a{color:#9cf;margin-right:12px}\n"
         "</style></head><body>\n";
    h += "<h1>aerowatch report: " + HtmlEscape(title) + "</h1>\n";
    h += "<nav><a href=\"#summary\">summary</a><a href=\"#timeline\">timeline</a>"
         "<a href=\"#probability\">probability</a><a href=\"#warnings\">warnings</a>"
         "<a href=\"#tracks\">tracks</a><a href=\"#contact-sheet\">contact sheet</a>"
         "<a href=\"#timings\">timings</a><a href=\"#parameters\">parameters</a></nav>\n";

    h += "<h2 id=\"summary\">Summary</h2>\n<table>\n";
    auto row = [&](const std::string& k, const std::string& v) {
      h += "<tr><th>" + HtmlEscape(k) + "</th><td>" + v + "</td></tr>\n";
    };
    row("video", HtmlEscape(o_.video));
    row("SHA-256", "<code>" + sha256 + "</code>");
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d frames, %dx%d, %.3f fps, %s", out.frames, info_.width_px,
                  info_.height_px, info_.fps, info_.codec.c_str());
    row("clip", HtmlEscape(buf));
    row("parameters", HtmlEscape(o_.params_source) + " (" + std::to_string(ChangedParams().size()) +
                          " changed from default)");
    row("tool", std::string("aerowatch ") + AW_VERSION);
    const auto& warnings = run.recorder.events.warnings;
    row("warnings", warnings.empty()
                        ? std::string("<span class=\"ok\">none</span>")
                        : "<span class=\"warn\">" + std::to_string(warnings.size()) + "</span>");
    row("tracks", std::to_string(tracks_.size()) + " in all, " + std::to_string(rows_.size()) +
                      " shown (warned, or with a tracks.csv row and at least " +
                      std::to_string(kNotableMinFrames) + " frames)");
    h += "</table>\n";
    if (!warnings.empty()) {
      h += "<table><tr><th>track</th><th>frame</th><th>time (s)</th><th>probability</th>"
           "<th>time to collision (s)</th><th>box (x, y, w, h px)</th></tr>\n";
      for (const WarningEvent& w : warnings) {
        std::snprintf(buf, sizeof buf, "%.0f, %.0f, %.0f, %.0f", w.box_px.x, w.box_px.y,
                      w.box_px.width, w.box_px.height);
        h += "<tr class=\"changed\"><td>#" + std::to_string(w.track_id) + "</td><td>" +
             std::to_string(w.frame) + "</td><td>" + Fmt("%.2f", w.time_s) + "</td><td>" +
             Fmt("%.2f", w.probability) + "</td><td>" + Fmt("%.1f", w.ttc_s) + "</td><td>" + buf +
             "</td></tr>\n";
      }
      h += "</table>\n";
    }
    if (out.has_eval) {
      h += "<h3 id=\"evaluation\">Against the ground truth (" + HtmlEscape(o_.gt_dir) + ")</h3>\n";
      h += EvalHtml(out);
    }

    h += "<h2 id=\"timeline\">Timeline</h2>\n" + Img(timeline_);
    h += "<h2 id=\"probability\">Approach probability (Fig. 8)</h2>\n" + Img(plot_);

    h += "<h2 id=\"warnings\">Warnings: the stages at each first warning</h2>\n";
    if (strips_.empty()) h += "<p>No warning in this clip.</p>\n";
    for (const Image& im : strips_) h += Img(im);

    h += "<h2 id=\"tracks\">Tracks</h2>\n";
    h += "<p>Key frames with every layer: features (blue kept, green new, red discarded), flow, "
         "difference heat map, masks (orange before, magenta after morphology), detections (cyan), "
         "track rectangles (yellow previous, red current, green Kalman)" +
         std::string(truth_.empty() ? "" : ", ground truth (white)") + ".</p>\n";
    h += "<table><tr><th>track</th><th>first</th><th>last</th><th>frames</th><th>p max</th>"
         "<th>area growth</th><th>tau (s)</th><th>warned at</th></tr>\n";
    const auto rows = SortedRows();
    for (const TrackRow* r : rows) {
      const TrackSummary& t = r->summary;
      const bool warned = t.first_warning_frame >= 0;
      h += std::string("<tr") + (warned ? " class=\"changed\"" : "") + "><td>#" +
           std::to_string(t.id) + "</td><td>" + std::to_string(t.first_frame + 1) + "</td><td>" +
           std::to_string(t.last_frame + 1) + "</td><td>" +
           std::to_string(t.last_frame - t.first_frame + 1) + "</td><td>" +
           Fmt("%.2f", t.max_probability) + "</td><td>" + Fmt("%.2f", t.area_growth) + "</td><td>" +
           (t.ttc_s > 0 ? Fmt("%.1f", t.ttc_s) : "-") + "</td><td>" +
           (warned ? std::to_string(t.first_warning_frame + 1) : "-") + "</td></tr>\n";
    }
    h += "</table>\n";
    for (const TrackRow* r : rows) {
      if (r->images.empty()) continue;
      h += "<h3 id=\"track-" + std::to_string(r->summary.id) + "\">Track #" +
           std::to_string(r->summary.id) + "</h3>\n";
      for (const std::string& f : r->images)
        for (const Image& im : key_images_)
          if (im.file == f) h += Img(im);
    }
    if (drawn_tracks_ < static_cast<int>(rows_.size()))
      h += "<p>Key frames drawn for " + std::to_string(drawn_tracks_) + " of " +
           std::to_string(rows_.size()) + " tracks (every warned track, then the first " +
           std::to_string(kMaxKeyTracks) + ").</p>\n";

    h += "<h2 id=\"contact-sheet\">Contact sheet</h2>\n";
    if (sheet_image_) h += Img(*sheet_image_);

    h += "<h2 id=\"timings\">Stage timings (ms per frame)</h2>\n<table><tr><th>stage</th>"
         "<th>mean</th><th>median</th><th>p95</th><th>max</th></tr>\n";
    const nlohmann::json t = Timings();
    for (const auto& [stage, v] : t.items()) {
      if (v.is_null()) continue;
      h += "<tr><td>" + stage + "</td><td>" + Fmt("%.2f", v.value("mean_ms", NAN)) + "</td><td>" +
           Fmt("%.2f", v.value("median_ms", NAN)) + "</td><td>" +
           Fmt("%.2f", v.value("p95_ms", NAN)) + "</td><td>" + Fmt("%.2f", v.value("max_ms", NAN)) +
           "</td></tr>\n";
    }
    h += "</table>\n";

    h += "<h2 id=\"parameters\">Parameters</h2>\n<p>Rows marked <b>(changed)</b> differ from the "
         "defaults.</p>\n" +
         ParamsHtml();
    h += "<h2 id=\"files\">Files</h2>\n<p>Beside this page: summary.json, tracks.csv, "
         "events.json, frames.csv (as <code>aerowatch track</code> writes them)" +
         std::string(overlay_ ? ", overlay.mp4" : "") + (out.has_eval ? ", eval.json" : "") +
         " and every image above as PNG.</p>\n";
    h += "</body></html>\n";
    return h;
  }

  const ReportOptions& o_;
  VideoInfo info_;
  ViewRenderer views_;
  cv::Size clip_;
  int64_t total_ = 0;
  int every_ = 1;
  cv::Size key_size_, strip_size_, sheet_size_;
  std::vector<std::vector<TruthObject>> truth_;
  int frames_seen_ = 0;
  ClipHistory history_;
  std::map<int, TrackSummary> tracks_;
  std::map<int, TrackKeys> keys_;
  std::map<int, int> deleted_at_;  // id -> frame (0-based) of its deletion, not yet finished
  std::vector<TrackRow> rows_;
  int drawn_tracks_ = 0;
  std::vector<Image> key_images_;
  std::vector<Image> strips_;
  std::vector<cv::Mat> sheet_;
  std::optional<Image> sheet_image_;
  Image plot_, timeline_;
  std::unique_ptr<VideoWriter> overlay_;
  double render_s_ = 0;
  std::array<DurationStats, kStageCount> timings_;
};

}  // namespace

ReportOutcome WriteReport(const ReportOptions& o, const TargetFactory& make_target,
                          const ReportProgress& progress) {
  const auto t0 = Clock::now();
  VideoInfo info;
  {
    const VideoSource probe(o.video);  // names a missing or bad video before anything is written
    info = probe.info();
  }
  const std::string sha256 = Sha256FileHex(o.video);
  EnsureOutputDir(o.out_dir);
  std::unique_ptr<RenderTarget> target =
      make_target(ReportBuilder::FramebufferFor(info, o.write_video));
  ReportBuilder builder(o, info, target.get());
  if (o.write_video) builder.OpenOverlay(o.out_dir + "/overlay.mp4");
  // tracks.csv, frames.csv stream into temporary names during the pass (no rows kept).
  TrackOutputWriter tracks(o.out_dir, /*log=*/false);
  TrackRun run;
  run.on_row = [&](const FrameRow& row, const TrackFrame& tf) {
    tracks.Add(row, tf);
    builder.OnRow(row);
  };
  std::optional<Error> broke;
  try {
    RunTrackOnVideo(o.video, o.params, &run, progress,
                    [&](const FrameResultPtr& r, const TrackFrame& tf) { builder.OnFrame(r, tf); });
  } catch (const Error& e) {
    if (run.batch.frames_done == 0 || !tracks.writable()) throw;
    broke = e;
  }
  if (run.batch.frames_done == 0)
    throw Error(ExitCode::kInputError, o.video + ": no decodable frame");
  const double pass_s = std::chrono::duration<double>(Clock::now() - t0).count();
  builder.Finish();
  ReportOutcome out;
  builder.WriteFiles(o.out_dir, run, &tracks, sha256, pass_s, &out);
  out.total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (broke)
    throw Error(broke->code() == ExitCode::kInputError ? ExitCode::kPartial : broke->code(),
                std::string(broke->what()) + " (stopped after frame " +
                    std::to_string(run.batch.frames_done) + "; report of the frames so far in " +
                    o.out_dir + ")");
  return out;
}

std::vector<SuiteEntry> WriteReportSuite(const std::string& out_dir, const Params& params,
                                         const std::string& params_source,
                                         const std::vector<std::string>& only,
                                         const TargetFactory& make_target,
                                         const std::function<void(const std::string&)>& on_scenario,
                                         const ReportProgress& progress) {
  const std::string scen_dir = BundledScenarioDir();
  const std::vector<std::string> files = ListScenarioFiles(scen_dir, only);
  if (files.empty()) throw Error(ExitCode::kInputError, scen_dir + ": no scenario to report on");
  EnsureOutputDir(out_dir);
  std::vector<SuiteEntry> entries;
  for (const std::string& f : files) {
    SuiteEntry e;
    e.name = fs::path(f).stem().string();
    if (on_scenario) on_scenario(e.name);
    const std::string scene = out_dir + "/scenes/" + e.name;
    EnsureScenarioClip(f, scene);
    ReportOptions ro;
    ro.video = scene + "/clip.mp4";
    ro.out_dir = out_dir + "/" + e.name;
    ro.params = params;
    ro.params_source = params_source;
    ro.gt_dir = scene;
    ro.title = e.name;
    e.outcome = WriteReport(ro, make_target, progress);
    e.report = e.name + "/index.html";
    e.score = ScoreSyntheticRun(e.outcome.eval);
    entries.push_back(std::move(e));
  }

  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>aerowatch "
      "report suite</title>\n<style>body{font-family:sans-serif;background:#16181b;color:#ddd;"
      "margin:24px}table{border-collapse:collapse}td,th{border:1px solid #444;padding:4px 10px;"
      "text-align:left}th{background:#25282c}a{color:#9cf}.warn{color:#ff6b5a}.ok{color:#7c7}"
      "</style></head><body>\n<h1>aerowatch report suite</h1>\n<p>Every bundled scenario "
      "(assets/scenarios), parameters: " +
      HtmlEscape(params_source) +
      ". Lead time: from the first warning to the closest approach (shortest over the "
      "approaching objects). The same numbers as <code>aerowatch eval-suite</code> (configuration "
      "default).</p>\n<table id=\"suite\"><tr><th>scenario</th><th>warned?</th><th>lead time "
      "(s)</th><th>range at warning (m)</th><th>false warnings</th><th>false / min</th>"
      "<th>MOTA</th><th>IDF1</th><th>ID switches</th><th>warnings</th><th>frames</th>"
      "<th>report</th></tr>\n";
  nlohmann::json j = nlohmann::json::array();
  for (const SuiteEntry& e : entries) {
    const SuiteScore& s = e.score;
    const bool missed = s.approaching > 0 && s.approaching_warned < s.approaching;
    const char* cls = missed || s.false_warnings > 0 ? "warn" : "ok";
    h += "<tr><td>" + HtmlEscape(e.name) + "</td><td class=\"" + cls + "\">" +
         HtmlEscape(s.WarnedText()) + "</td><td>" + Fmt("%.2f", s.lead_time_s) + "</td><td>" +
         Fmt("%.0f", s.range_at_warning_m) + "</td><td class=\"" +
         (s.false_warnings > 0 ? "warn" : "ok") + "\">" + std::to_string(s.false_warnings) +
         "</td><td>" + Fmt("%.2f", s.false_warnings_per_min) + "</td><td>" + Fmt("%.3f", s.mota) +
         "</td><td>" + Fmt("%.3f", s.idf1) + "</td><td>" + std::to_string(s.id_switches) +
         "</td><td>" + std::to_string(e.outcome.warnings) + "</td><td>" +
         std::to_string(e.outcome.frames) + "</td><td><a href=\"" + HtmlEscape(e.report) + "\">" +
         HtmlEscape(e.report) + "</a></td></tr>\n";
    j.push_back({{"scenario", e.name},
                 {"report", e.report},
                 {"approaching", s.approaching},
                 {"approaching_warned", s.approaching_warned},
                 {"lead_time_s", Num(s.lead_time_s)},
                 {"range_at_warning_m", Num(s.range_at_warning_m)},
                 {"false_warnings", s.false_warnings},
                 {"false_warnings_per_min", Num(s.false_warnings_per_min)},
                 {"mota", Num(s.mota)},
                 {"idf1", Num(s.idf1)},
                 {"id_switches", s.id_switches},
                 {"warnings", e.outcome.warnings},
                 {"frames", e.outcome.frames}});
  }
  h += "</table>\n</body></html>\n";
  WriteFileAtomic(out_dir + "/index.html", h);
  WriteFileAtomic(
      out_dir + "/suite.json",
      nlohmann::json{{"aerowatch_report_suite", 1}, {"version", AW_VERSION}, {"scenarios", j}}.dump(
          2) +
          "\n");
  return entries;
}

}  // namespace aw::ui
