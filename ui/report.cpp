#include "ui/report.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <tuple>

#include "core/common/duration_stats.hpp"
#include "core/common/error.hpp"
#include "core/common/file_hash.hpp"
#include "core/common/fs_util.hpp"
#include "core/eval/clip_truth.hpp"
#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"
#include "core/params/params_io.hpp"
#include "core/pipeline/batch.hpp"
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

// Tracks drawn in all below which an unwarned track that ends has its key frames drawn too.
constexpr int kMaxKeyTracks = 8;
constexpr int kMaxStrips = 24;         // warning stage strips
constexpr int kMaxSheetCells = 240;    // contact sheet cells
constexpr int kNotableMinFrames = 10;  // a track with tracks.csv rows and this long is shown
constexpr int kKeyMaxW = 960, kKeyMaxH = 720;
constexpr int kStripCellW = 400;
constexpr int kSheetCellW = 320;
constexpr int kSheetColumns = 6;
const cv::Size kPlotSize(1200, 320);
constexpr int kTimelineW = 1200;
constexpr int kPlotTracks = 8;  // tracks in the probability plot (warned ones always)
constexpr int kFilmCellPx = 220;
const cv::Size kScrubberSize(1200, 84);

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The plotted series (DrawProbabilityPlot) and its dashed threshold, in words, under the
// decision of `params`.
std::string PlottedSeries(const Params& params) {
  return params.warning.decision == WarningDecision::kPaper ? "Approach probability p (Fig. 8)"
                                                            : "Warning probability p_warn";
}
std::string PlottedThreshold(const Params& params) {
  return (params.warning.decision == WarningDecision::kPaper
              ? "the paper decision's threshold, warning.probability_threshold "
              : "the collision decision's threshold, collision.p_star ") +
         Fmt("%.2f", DecisionThreshold(params));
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
  std::string file;   // name inside the report folder (.png or .jpg)
  std::string title;  // caption on the page
  std::vector<unsigned char> bytes;
  cv::Size size;
  const char* Mime() const {
    return file.size() > 4 && file.compare(file.size() - 4, 4, ".jpg") == 0 ? "image/jpeg"
                                                                            : "image/png";
  }
};

constexpr int kJpegQuality = 85;

// PNG for plots (flat colours, text), JPEG for pictures of frames (a tenth of the bytes).
Image MakeImage(const std::string& file, const std::string& title, const cv::Mat& bgr) {
  Image im;
  im.file = file;
  im.title = title;
  im.size = bgr.size();
  const bool jpeg = file.size() > 4 && file.compare(file.size() - 4, 4, ".jpg") == 0;
  const std::vector<int> flags =
      jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, kJpegQuality} : std::vector<int>{};
  if (!cv::imencode(jpeg ? ".jpg" : ".png", bgr, im.bytes, flags))
    throw Error(ExitCode::kFailure, file + ": image encoding failed");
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
  // Gave up its first and largest frames to keep the held frames bounded (LimitHeldFrames):
  // they are not taken again, so a later frame is never shown as the first detection.
  bool released = false;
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

// ---- Inputs, checked before the first frame --------------------------------------------

// The --gt folder: its boxes per frame for the views and its approach labels.
struct TruthInput {
  std::vector<std::vector<TruthObject>> frames;  // LoadClipTruth: index = 0-based frame
  std::vector<GtObject> objects;                 // gt_objects.json (synthetic clips)
  bool has_objects = false;
};

TruthInput CheckTruthDir(const std::string& dir) {
  TruthInput t;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(ExitCode::kInputError, dir + ": no such ground-truth folder (--gt)");
  const std::string gt = dir + "/gt.csv";
  if (!fs::is_regular_file(gt, ec))
    throw Error(ExitCode::kInputError, gt + ": missing (a --gt folder holds gt.csv)");
  (void)ReadMotCsv(gt);  // names the first malformed line
  t.frames = LoadClipTruth(dir);
  if (fs::exists(dir + "/gt_frames.csv", ec)) (void)ReadGtFrames(dir + "/gt_frames.csv");
  if (fs::exists(dir + "/gt_objects.json", ec)) {
    t.objects = ReadGtObjects(dir + "/gt_objects.json");
    t.has_objects = true;
  }
  return t;
}

// Per frame of a run, from its frames.csv, events.json and tracks.csv: what the timeline marks.
enum MarkBits : unsigned char { kMarkDetections = 1, kMarkWarned = 2, kMarkFault = 4 };
struct RunMarks {
  std::vector<unsigned char> bits;  // index = 0-based frame
  std::vector<int> warning_frames;  // 0-based frames of the warning events
};

RunMarks LoadMarks(const std::string& frames_csv, const EventsFile& events,
                   const std::vector<MotRow>& tracks) {
  const std::string text = ReadFileText(frames_csv);
  RunMarks m;
  size_t pos = text.find('\n');
  if (pos == std::string::npos) throw Error(ExitCode::kInputError, frames_csv + ": no header");
  std::vector<std::string> header;
  {
    std::string cell;
    for (size_t i = 0; i < pos; ++i) {
      if (text[i] == ',') {
        header.push_back(cell);
        cell.clear();
      } else if (text[i] != '\r') {
        cell += text[i];
      }
    }
    header.push_back(cell);
  }
  auto col = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw Error(ExitCode::kInputError, frames_csv + ": no column '" + name + "'");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t c_frame = col("frame"), c_ok = col("homography_ok"), c_det = col("detections"),
               c_dec = col("decode_error");
  int line = 1;
  std::vector<std::string> cells;
  while (pos + 1 < text.size()) {
    const size_t end = std::min(text.find('\n', pos + 1), text.size());
    ++line;
    cells.clear();
    std::string cell;
    for (size_t i = pos + 1; i < end; ++i) {
      if (text[i] == ',') {
        cells.push_back(cell);
        cell.clear();
      } else if (text[i] != '\r') {
        cell += text[i];
      }
    }
    cells.push_back(cell);
    pos = end;
    if (cells.size() == 1 && cells[0].empty()) continue;
    if (cells.size() < header.size())
      throw Error(ExitCode::kInputError,
                  frames_csv + ":" + std::to_string(line) + ": fewer cells than the header");
    char* e = nullptr;
    const long k = std::strtol(cells[c_frame].c_str(), &e, 10);
    if (e == cells[c_frame].c_str() || k < 1 || k > 100000000)
      throw Error(ExitCode::kInputError,
                  frames_csv + ":" + std::to_string(line) + ": bad frame number");
    if (static_cast<long>(m.bits.size()) < k) m.bits.resize(static_cast<size_t>(k), 0);
    unsigned char b = 0;
    if (std::atof(cells[c_det].c_str()) > 0) b |= kMarkDetections;
    if ((k > 1 && cells[c_ok] == "0") || cells[c_dec] == "1") b |= kMarkFault;
    m.bits[static_cast<size_t>(k - 1)] = b;
  }
  // A warned track is marked from its first warning on, in every frame it has a row.
  std::map<int, int> warned_from;  // track id -> 1-based frame
  for (const WarningEvent& w : events.warnings) {
    m.warning_frames.push_back(w.frame - 1);
    const auto it = warned_from.find(w.track_id);
    if (it == warned_from.end() || w.frame < it->second) warned_from[w.track_id] = w.frame;
  }
  for (const MotRow& r : tracks) {
    const auto it = warned_from.find(r.id);
    if (it != warned_from.end() && r.frame >= it->second &&
        r.frame <= static_cast<int>(m.bits.size()))
      m.bits[static_cast<size_t>(r.frame - 1)] |= kMarkWarned;
  }
  return m;
}

// The timeline of a run as an image `width` wide: label, then one strip (red: a warned track
// is on screen, cyan: detections, grey: no homography or decode error), white ticks at the
// warning events, frame numbers under it. `frames` sets the scale (both runs of a compare
// share it).
cv::Mat DrawTimeline(const RunMarks& m, int frames, int width, const std::string& label) {
  constexpr int kLabelW = 120, kTop = 6, kStripH = 20, kH = 44;
  cv::Mat img(kH, width, CV_8UC3, cv::Scalar(25, 22, 20));
  cv::putText(img, label, cv::Point(6, kTop + 15), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  const int x0 = kLabelW, x1 = width - 10;
  const double per = static_cast<double>(x1 - x0) / std::max(frames, 1);
  cv::rectangle(img, cv::Rect(x0, kTop, x1 - x0, kStripH), cv::Scalar(40, 36, 34), cv::FILLED);
  for (int c = x0; c < x1; ++c) {
    const int k0 = static_cast<int>((c - x0) / per);
    const int k1 = std::max(k0 + 1, static_cast<int>((c + 1 - x0) / per));
    int bits = 0;
    for (int k = k0; k < k1 && k < static_cast<int>(m.bits.size()); ++k)
      bits |= m.bits[static_cast<size_t>(k)];
    cv::Scalar col;
    if (bits & kMarkWarned)
      col = cv::Scalar(70, 80, 235);
    else if (bits & kMarkFault)
      col = cv::Scalar(120, 120, 120);
    else if (bits & kMarkDetections)
      col = cv::Scalar(200, 190, 60);
    else
      continue;
    cv::line(img, cv::Point(c, kTop), cv::Point(c, kTop + kStripH - 1), col);
  }
  for (int k : m.warning_frames) {
    const int x = x0 + static_cast<int>((k + 0.5) * per);
    cv::line(img, cv::Point(x, kTop - 4), cv::Point(x, kTop + kStripH + 2),
             cv::Scalar(255, 255, 255), 2);
  }
  const int step = std::max(1, static_cast<int>(std::ceil(100.0 / std::max(per, 1e-3))));
  for (int k = 0; k < frames; k += step) {
    const int x = x0 + static_cast<int>((k + 0.5) * per);
    cv::line(img, cv::Point(x, kTop + kStripH), cv::Point(x, kTop + kStripH + 3),
             cv::Scalar(150, 150, 150));
    cv::putText(img, std::to_string(k + 1), cv::Point(x + 2, kH - 4), cv::FONT_HERSHEY_SIMPLEX,
                0.35, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  }
  return img;
}

// The run a report is compared with (--compare): an earlier report folder, or the clip tracked
// again with a parameter file into DIR/compare/.
struct OtherRun {
  std::string label;   // how the page names it
  std::string source;  // the --compare argument
  bool from_params_file = false;
  Params params;
  std::string params_source;
  EventsFile events;
  std::vector<MotRow> tracks;
  RunMarks marks;
  int frames = 0;
  bool has_eval = false;
  RunEvaluation eval;
};

void LoadRunFolder(const std::string& dir, OtherRun* o) {
  o->events = ReadEventsJson(dir + "/events.json");
  o->tracks = ReadMotCsv(dir + "/tracks.csv");
  o->marks = LoadMarks(dir + "/frames.csv", o->events, o->tracks);
  o->frames = static_cast<int>(o->marks.bits.size());
}

// Checks --compare before any work: a parameter file (loaded and checked), or a report folder
// of the clip with hash `sha256` (loaded whole: it may be the output folder itself).
OtherRun CheckCompare(const std::string& path, const std::string& sha256,
                      const std::string& gt_dir) {
  OtherRun o;
  o.source = path;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const std::string sp = path + "/summary.json";
    if (!fs::is_regular_file(sp, ec))
      throw Error(ExitCode::kInputError,
                  path + ": not a report folder (no summary.json) for --compare");
    nlohmann::json sum;
    try {
      sum = nlohmann::json::parse(ReadFileText(sp));
    } catch (const nlohmann::json::exception& e) {
      throw Error(ExitCode::kInputError, sp + ": not valid JSON (" + e.what() + ")");
    }
    if (!sum.is_object() || !sum.contains("aerowatch_report") || !sum.contains("params") ||
        !sum.contains("input") || !sum["input"].is_object())
      throw Error(ExitCode::kInputError, sp + ": not an aerowatch report summary");
    const std::string other_sha = sum["input"].value("sha256", std::string());
    if (other_sha != sha256)
      throw Error(ExitCode::kInputError, path + ": a report of another clip (sha256 " +
                                             other_sha.substr(0, 12) + "..., this clip " +
                                             sha256.substr(0, 12) + "...)");
    std::vector<std::string> errors;
    ApplyParamsJson(sum["params"], &o.params, &errors);
    if (!errors.empty()) throw Error(ExitCode::kInputError, sp + ": params: " + errors.front());
    o.params_source = sum.value("params_source", std::string("?"));
    o.label = "earlier report " + path;
    LoadRunFolder(path, &o);
    if (!gt_dir.empty()) {
      o.eval = EvaluateRunDirs(gt_dir, path);
      o.has_eval = true;
    }
  } else if (fs::is_regular_file(path, ec)) {
    o.params = LoadParamsFile(path);
    o.params_source = path;
    o.from_params_file = true;
    o.label = "parameters " + path;
  } else {
    throw Error(ExitCode::kInputError,
                path + ": no such parameter file or report folder (--compare)");
  }
  return o;
}

// Names the report writes into its folder (ui/report.hpp): the fixed ones and the numbered
// images. Only files of these names are removed as stale.
bool IsReportFileName(const std::string& n) {
  // The PNG forms of the frame images count too (a folder may hold a report of another
  // aerowatch version).
  static const std::array<const char*, 13> kFixed = {
      "index.html",       "summary.json",        "tracks.csv",           "events.json",
      "frames.csv",       "eval.json",           "overlay.mp4",          "timeline.png",
      "probability.png",  "probability_all.png", "timeline_compare.png", "contact_sheet.jpg",
      "contact_sheet.png"};
  for (const char* f : kFixed)
    if (n == f) return true;
  auto numbered = [&](const std::string& prefix, const std::vector<std::string>& suffixes) {
    if (n.rfind(prefix, 0) != 0) return false;
    size_t i = prefix.size();
    const size_t digits = i;
    while (i < n.size() && std::isdigit(static_cast<unsigned char>(n[i]))) ++i;
    if (i == digits) return false;
    const std::string rest = n.substr(i);
    return std::find(suffixes.begin(), suffixes.end(), rest) != suffixes.end();
  };
  return numbered("warning_frame_", {".png", ".jpg"}) ||
         numbered("filmstrip_track_", {".png", ".jpg"}) ||
         numbered("track_", {"_first.png", "_warning.png", "_closest.png", "_first.jpg",
                             "_warning.jpg", "_closest.jpg", "_largest.jpg"});
}

// Removes the report-named regular files of `dir` that this run did not write (`written`), and
// DIR/compare/'s run files when this run has no parameter-file compare.
void RemoveStale(const std::string& dir, const std::vector<std::string>& written,
                 bool compare_written) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (!e.is_regular_file(ec) || e.is_symlink(ec) || !IsReportFileName(n)) continue;
    if (std::find(written.begin(), written.end(), n) == written.end()) fs::remove(e.path(), ec);
  }
  if (compare_written) return;
  const std::string cdir = dir + "/compare";
  if (!fs::is_directory(cdir, ec) || fs::is_symlink(cdir, ec)) return;
  for (const char* f : {"tracks.csv", "events.json", "frames.csv", "eval.json"})
    fs::remove(cdir + "/" + f, ec);
  fs::remove(cdir, ec);  // only when now empty
}

class ReportBuilder {
 public:
  ReportBuilder(const ReportOptions& o, const VideoInfo& info, RenderTarget* target,
                TruthInput truth, OtherRun* other)
      : o_(o),
        info_(info),
        views_(target),
        clip_(info.width_px, info.height_px),
        truth_(std::move(truth.frames)),
        objects_(std::move(truth.objects)),
        has_objects_(truth.has_objects),
        other_(other) {
    total_ = info.frame_count;
    every_ = o.every > 0
                 ? o.every
                 : std::max<int>(1, static_cast<int>((std::max<int64_t>(total_, 1) + 23) / 24));
    key_size_ = FitSize(clip_.width, clip_.height, kKeyMaxW, kKeyMaxH);
    strip_size_ = FitWidth(clip_.width, clip_.height, kStripCellW);
    sheet_size_ = FitWidth(clip_.width, clip_.height, kSheetCellW);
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
  // The clip fitted into 2048x(1280 - toolbar), a clip whose shorter side is under
  // kOverlayMinSidePx scaled up to it (within the same box), each side even (4:2:0) and at
  // least 2: a 1x1 clip gives a 64x64 video.
  static constexpr int kOverlayMinSidePx = 64;
  static cv::Size OverlaySize(const VideoInfo& info) {
    const int max_w = 2048, max_h = 1280 - ViewRenderer::kToolbarPx;
    cv::Size s = FitSize(info.width_px, info.height_px, max_w, max_h);
    const int short_side = std::min(s.width, s.height);
    if (short_side < kOverlayMinSidePx) {
      const double up = static_cast<double>(kOverlayMinSidePx) / short_side;
      s = {std::min(max_w, static_cast<int>(std::lround(s.width * up))),
           std::min(max_h, static_cast<int>(std::lround(s.height * up)))};
    }
    return {std::max(2, s.width & ~1), std::max(2, s.height & ~1)};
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
    mark.detections = static_cast<int>(r->detection.detections.size());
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
      if (!keys.first.frame && !keys.released && t.has_detection) keys.first = {framed(), k, 0};
      if (t.has_detection && !keys.released) {
        const double a = t.detection_box_px.area();
        if (!keys.largest.frame || a > keys.largest.area_px2) keys.largest = {framed(), k, a};
      }
      if (std::find(tf.new_warning_ids.begin(), tf.new_warning_ids.end(), t.id) !=
          tf.new_warning_ids.end())
        keys.warning = {framed(), k, 0};
      if (t.state == TrackState::kDeleted) deleted_at_[t.id] = k;
      if (t.has_detection && !on_truth_.count(t.id))
        if (const std::vector<TruthObject>* truth = TruthAt(k))
          for (const TruthObject& g : *truth)
            if (g.box.conf > 0 &&
                ExtendedIoU(cv::Rect2d(g.box.x_px, g.box.y_px, g.box.w_px, g.box.h_px),
                            t.detection_box_px) >= kMatchIoU) {
              on_truth_.insert(t.id);
              break;
            }
    }
    LimitHeldFrames();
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
    if (overlay_) DrawOverlayFrame(framed(), !tf.new_warning_ids.empty());
    render_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  // Distinct frames held for the key images of open tracks, at most max_held_key_frames: past
  // that, unwarned tracks give up their first and largest frames, unshown ones before shown ones,
  // each the fewest frames alive first (a warned track keeps its frames). Each held frame keeps
  // its pipeline images alive, so this bounds the report's memory on a clip of any length.
  void LimitHeldFrames() {
    auto held = [this] {
      held_.clear();
      for (const auto& [id, keys] : keys_)
        for (const KeyFrame* f : {&keys.first, &keys.warning, &keys.largest})
          if (f->frame) held_.push_back(f->frame.get());
      std::sort(held_.begin(), held_.end());
      return static_cast<size_t>(std::unique(held_.begin(), held_.end()) - held_.begin());
    };
    size_t n = held();
    held_peak_ = std::max(held_peak_, n);
    if (n <= static_cast<size_t>(o_.max_held_key_frames)) return;
    std::vector<std::tuple<bool, size_t, int>> unwarned;  // (shown, frames alive, id)
    for (const auto& [id, keys] : keys_)
      if (!keys.warning.frame && tracks_.at(id).first_warning_frame < 0 &&
          (keys.first.frame || keys.largest.frame))
        unwarned.emplace_back(keys.shown, tracks_.at(id).probability.size(), id);
    std::sort(unwarned.begin(), unwarned.end());
    for (const auto& [shown, alive, id] : unwarned) {
      if (n <= static_cast<size_t>(o_.max_held_key_frames)) break;
      TrackKeys& keys = keys_.at(id);
      keys.first = {};
      keys.largest = {};
      keys.released = true;
      ++released_tracks_;
      n = held();
    }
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
    // The plot of the notable tracks: every warned one, those on a truth object, then the
    // longest, at most kPlotTracks; each labelled with its id at its peak.
    std::vector<const TrackSummary*> pick;
    auto picked = [&](int id) {
      return std::any_of(pick.begin(), pick.end(),
                         [&](const TrackSummary* t) { return t->id == id; });
    };
    for (const TrackSummary& t : history_.tracks)
      if (t.first_warning_frame >= 0) pick.push_back(&t);
    for (const TrackSummary& t : history_.tracks)
      if (static_cast<int>(pick.size()) < kPlotTracks && on_truth_.count(t.id) && !picked(t.id))
        pick.push_back(&t);
    std::vector<const TrackSummary*> by_length;
    for (const TrackSummary& t : history_.tracks)
      if (!picked(t.id) && t.probability.size() >= 3) by_length.push_back(&t);
    std::stable_sort(by_length.begin(), by_length.end(),
                     [](const TrackSummary* a, const TrackSummary* b) {
                       return a->probability.size() > b->probability.size();
                     });
    for (const TrackSummary* t : by_length)
      if (static_cast<int>(pick.size()) < kPlotTracks) pick.push_back(t);
    ClipHistory few;
    few.frames_done = history_.frames_done;
    few.frame_count = history_.frame_count;
    for (const TrackSummary* t : pick) few.tracks.push_back(*t);
    cv::Mat plot = views_.ProbabilityPlot(s, few, kPlotSize);
    LabelPlot(&plot, few, s);
    std::string which;
    for (const TrackSummary* t : pick)
      which += (which.empty() ? "#" : ", #") + std::to_string(t->id);
    plot_tracks_ = static_cast<int>(pick.size());
    const std::string series = PlottedSeries(s.params);
    plot_ = MakeImage("probability.png",
                      series + " of the notable tracks (" + which +
                          ": warned in red, the first warned in white, then those on a truth "
                          "object and the longest) against frame; dashed: " +
                          PlottedThreshold(s.params) + "; cursor at the first warning",
                      plot);
    if (history_.tracks.size() > pick.size())
      plot_all_ = MakeImage("probability_all.png",
                            series + " of all " + std::to_string(history_.tracks.size()) +
                                " tracks (one-frame blips left out)",
                            views_.ProbabilityPlot(s, history_, kPlotSize));
    if (overlay_) overlay_->Close();
  }

  // Writes each plotted track's id at its peak, in the geometry DrawProbabilityPlot uses.
  static void LabelPlot(cv::Mat* plot, const ClipHistory& h, const UiState& s) {
    if (s.frame_count <= 0) return;
    const double left = 34, right = 8, top = 6, bottom = 14;
    const double ax = left, bx = plot->cols - right, ay = top, by = plot->rows - bottom;
    const double per = (bx - ax) / s.frame_count;
    std::vector<cv::Rect> used;
    for (const TrackSummary& t : h.tracks) {
      const std::vector<std::pair<int, float>>& series =
          t.DecisionSeries(s.params.warning.decision);
      if (series.empty()) continue;
      const auto peak =
          std::max_element(series.begin(), series.end(),
                           [](const auto& a, const auto& b) { return a.second < b.second; });
      const std::string text = "#" + std::to_string(t.id);
      int x = static_cast<int>(ax + (peak->first + 0.5) * per) + 3;
      int y = static_cast<int>(by - std::clamp(static_cast<double>(peak->second), 0.0, 1.0) *
                                        (by - ay)) -
              3;
      y = std::max(y, static_cast<int>(ay) + 24);
      cv::Rect r(x, y - 12, 9 * static_cast<int>(text.size()), 14);
      for (int tries = 0; tries < 8; ++tries) {  // step down past labels already placed
        bool hit = false;
        for (const cv::Rect& u : used) hit = hit || (u & r).area() > 0;
        if (!hit) break;
        r.y += 14;
      }
      x = std::min(r.x, plot->cols - r.width - 2);
      r.x = x;
      used.push_back(r);
      const cv::Scalar col = t.id == s.selected_track     ? cv::Scalar(255, 255, 255)
                             : t.first_warning_frame >= 0 ? cv::Scalar(90, 110, 255)
                                                          : cv::Scalar(230, 170, 110);
      cv::putText(*plot, text, cv::Point(r.x, r.y + 12), cv::FONT_HERSHEY_SIMPLEX, 0.42, col, 1,
                  cv::LINE_AA);
    }
  }

  // `tracks` holds the streamed tracks.csv, frames.csv (committed here, with events.json).
  // With a parameter-file compare, *other_ is complete by now.
  void WriteFiles(const std::string& dir, const TrackRun& run, TrackOutputWriter* tracks,
                  const std::string& sha256, double pass_s, ReportOutcome* out) {
    tracks->Commit(run.recorder.events);
    if (!o_.gt_dir.empty()) {
      out->eval = EvaluateRunDirs(o_.gt_dir, dir);
      out->has_eval = true;
      WriteFileAtomic(dir + "/eval.json", RunEvaluationJson(out->eval));
    }
    my_tracks_ = ReadMotCsv(dir + "/tracks.csv");
    marks_ = LoadMarks(dir + "/frames.csv", run.recorder.events, my_tracks_);
    timeline_ = MakeImage("timeline.png",
                          "Timeline: red = a warned track is on screen (from its first warning), "
                          "white tick = a warning, cyan = detections, grey = no homography or "
                          "decode error",
                          DrawTimeline(marks_, frames_seen_, kTimelineW, "this run"));
    if (other_ != nullptr) {
      const int n = std::max(frames_seen_, other_->frames);
      cv::Mat both;
      cv::vconcat(DrawTimeline(marks_, n, kTimelineW, "this run"),
                  DrawTimeline(other_->marks, n, kTimelineW, "other run"), both);
      timeline_compare_ = MakeImage("timeline_compare.png",
                                    "Both timelines on one frame scale: this run above, " +
                                        other_->label + " below (colours as in the timeline)",
                                    both);
    }
    if (!sheet_.empty()) sheet_image_ = ComposeSheet();
    std::vector<const Image*> images = {&timeline_, &plot_};
    if (plot_all_) images.push_back(&*plot_all_);
    if (timeline_compare_) images.push_back(&*timeline_compare_);
    for (const Image& im : films_) images.push_back(&im);
    for (const Image& im : strips_) images.push_back(&im);
    for (const Image& im : key_images_) images.push_back(&im);
    if (sheet_image_) images.push_back(&*sheet_image_);
    for (const Image* im : images)
      WriteFileAtomic(
          dir + "/" + im->file,
          std::string_view(reinterpret_cast<const char*>(im->bytes.data()), im->bytes.size()));
    out->frames = static_cast<int>(run.batch.frames_done);
    out->warnings = static_cast<int>(run.recorder.events.warnings.size());
    out->tracks = static_cast<int>(rows_.size());
    out->pass_s = pass_s;
    std::vector<std::string> files;
    const std::string summary = SummaryJson(run, sha256, pass_s, *out, images, &files);
    WriteFileAtomic(dir + "/summary.json", summary);
    const std::string html = Html(run, sha256, *out);
    out->index_html = dir + "/index.html";
    out->html_bytes = html.size();
    WriteFileAtomic(out->index_html, html);
    RemoveStale(dir, files, other_ != nullptr && other_->from_params_file);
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
    const bool draw =
        warned ? drawn_warned_ < o_.max_warned_key_tracks : drawn_tracks_ < kMaxKeyTracks;
    if (warned && !draw) ++undrawn_warned_;
    if (draw) {
      ++drawn_tracks_;
      if (warned) ++drawn_warned_;
      struct Pick {
        const KeyFrame* key;
        const char* what;
        const char* tag;
      };
      std::vector<int> done;
      for (const Pick& p : {Pick{&keys.first, "first detection", "first"},
                            Pick{&keys.warning, "first warning", "warning"},
                            Pick{&keys.largest, "largest box", "largest"}}) {
        if (!p.key->frame) continue;
        if (std::find(done.begin(), done.end(), p.key->index) != done.end()) continue;
        done.push_back(p.key->index);
        UiState s = StateAt(p.key->index);
        s.selected_track = id;
        s.layers[static_cast<size_t>(Layer::kDifference)] = {true, 0.5f};
        s.layers[static_cast<size_t>(Layer::kMaskRaw)] = {true, 0.35f};
        s.layers[static_cast<size_t>(Layer::kFlow)] = {true, 0.8f};
        const ShownFramePtr shown = MakeShownFrame(p.key->frame, 1, true);
        const cv::Mat img = views_.Canvas(s, *shown, key_size_, TruthAt(p.key->index));
        char file[96], title[160];
        std::snprintf(file, sizeof file, "track_%d_%s.jpg", id, p.tag);
        std::snprintf(title, sizeof title, "Track #%d, %s: frame %d (%.2f s)", id, p.what,
                      p.key->index + 1, p.key->frame->time_s);
        key_images_.push_back(MakeImage(file, title, img));
        row.images.push_back(file);
      }
    }
    if (warned && draw) DrawFilmstrip(id, keys);
    rows_.push_back(std::move(row));
  }

  // The box of track `id` in a key frame (its detection, else its Kalman box).
  static std::optional<cv::Rect2d> BoxIn(const KeyFrame& key, int id) {
    if (!key.frame || !key.frame->tracks) return std::nullopt;
    for (const TrackReport& t : key.frame->tracks->tracks)
      if (t.id == id) return t.has_detection ? t.detection_box_px : t.kalman_box_px;
    return std::nullopt;
  }

  // Per warned track: the target zoomed, at its first detection, first warning and largest box,
  // each cell a square of three times the box's longer side (at least 40 px of the frame), with
  // detections, tracks and truth.
  void DrawFilmstrip(int id, const TrackKeys& keys) {
    const std::array<std::pair<const KeyFrame*, const char*>, 3> picks = {
        {{&keys.first, "first detection"},
         {&keys.warning, "first warning"},
         {&keys.largest, "largest box"}}};
    const double warn_t = keys.warning.frame ? keys.warning.frame->time_s : NAN;
    std::vector<cv::Mat> cells;
    std::vector<int> done;
    for (const auto& [key, what] : picks) {
      const auto b = BoxIn(*key, id);
      if (!b || std::find(done.begin(), done.end(), key->index) != done.end()) continue;
      done.push_back(key->index);
      const double side = std::clamp(std::max(b->width, b->height) * 3.0, 40.0,
                                     static_cast<double>(std::min(clip_.width, clip_.height)));
      // The frame's own pixels, magnified; the track's box red, truth boxes white (no labels).
      const cv::Mat& gray = key->frame->gray;
      const int side_px = static_cast<int>(std::lround(side));
      cv::Rect crop(static_cast<int>(std::lround(b->x + b->width / 2)) - side_px / 2,
                    static_cast<int>(std::lround(b->y + b->height / 2)) - side_px / 2, side_px,
                    side_px);
      crop.x = std::clamp(crop.x, 0, std::max(0, gray.cols - crop.width));
      crop.y = std::clamp(crop.y, 0, std::max(0, gray.rows - crop.height));
      crop &= cv::Rect(0, 0, gray.cols, gray.rows);
      if (crop.area() <= 0) continue;
      const double zoom_f = static_cast<double>(kFilmCellPx) / crop.width;
      cv::Mat zoom_gray, zoom;
      cv::resize(gray(crop), zoom_gray, cv::Size(kFilmCellPx, kFilmCellPx), 0, 0,
                 zoom_f >= 3 ? cv::INTER_NEAREST : cv::INTER_AREA);
      cv::cvtColor(zoom_gray, zoom, cv::COLOR_GRAY2BGR);
      auto draw = [&](const cv::Rect2d& r, const cv::Scalar& col) {
        cv::rectangle(zoom,
                      cv::Rect(static_cast<int>((r.x - crop.x) * zoom_f),
                               static_cast<int>((r.y - crop.y) * zoom_f),
                               std::max(1, static_cast<int>(r.width * zoom_f)),
                               std::max(1, static_cast<int>(r.height * zoom_f))),
                      col, 1);
      };
      if (const std::vector<TruthObject>* truth = TruthAt(key->index))
        for (const TruthObject& g : *truth)
          draw(cv::Rect2d(g.box.x_px, g.box.y_px, g.box.w_px, g.box.h_px),
               cv::Scalar(255, 255, 255));
      draw(*b, cv::Scalar(60, 60, 255));
      char cap[96], cap2[96];
      if (std::isfinite(warn_t) && key != &keys.warning)
        std::snprintf(cap, sizeof cap, "f%d  %+.2f s  x%.1f", key->index + 1,
                      key->frame->time_s - warn_t, zoom_f);
      else
        std::snprintf(cap, sizeof cap, "f%d  %.2f s  x%.1f", key->index + 1, key->frame->time_s,
                      zoom_f);
      std::snprintf(cap2, sizeof cap2, "%s", what);
      cells.push_back(WithCaption(WithCaption(zoom, cap2), cap));
      cells.push_back(cv::Mat(cells.back().rows, 6, CV_8UC3, cv::Scalar(20, 18, 17)));
    }
    if (cells.empty()) return;
    cells.pop_back();
    cv::Mat strip;
    cv::hconcat(cells, strip);
    char file[64], title[200];
    std::snprintf(file, sizeof file, "filmstrip_track_%d.jpg", id);
    std::snprintf(
        title, sizeof title,
        "Track #%d zoomed: its box (red) and the truth (white) in a square of three times "
        "the box, magnification under each; first detection, first warning, largest "
        "box; times relative to the warning",
        id);
    films_.push_back(MakeImage(file, title, strip));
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
    std::vector<cv::Mat> cells{WithCaption(frame, cap), WithCaption(diff, "warped difference"),
                               WithCaption(mask, "mask after morphology"),
                               WithCaption(rects, "detections and track rectangles")};
    // With the track-before-detect channel on: its filter response and statistic (heat, with
    // their scales and the channel's candidates).
    const bool tbd = !r->tbd.statistic_map.empty();
    if (tbd) {
      cv::Mat response, statistic;
      a.side_layer = Layer::kTbdResponse;
      views_.SideBySide(a, *plain, strip_size_, &unused, &response);
      a.side_layer = Layer::kTbdStatistic;
      views_.SideBySide(a, *plain, strip_size_, &unused, &statistic);
      cells.push_back(WithCaption(response, "tbd filter response"));
      cells.push_back(WithCaption(statistic, "tbd statistic"));
    }
    cv::Mat strip;
    cv::hconcat(cells, strip);
    std::string ids;
    for (int id : tf.new_warning_ids) ids += (ids.empty() ? "#" : ", #") + std::to_string(id);
    char file[64], title[320];
    std::snprintf(file, sizeof file, "warning_frame_%d.jpg", k + 1);
    std::snprintf(title, sizeof title,
                  "First warning of track %s at frame %d (%.2f s): frame, warped difference, "
                  "mask, rectangles%s",
                  ids.c_str(), k + 1, r->time_s,
                  tbd ? ", track-before-detect filter response and statistic" : "");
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

  // `first_warning`: a track warns for the first time in this frame (the video's poster is the
  // first such frame, else the clip's first).
  void DrawOverlayFrame(const FrameResultPtr& r, bool first_warning) {
    UiState s = StateAt(r->frame_index);
    OnlyLayers(&s, {Layer::kDetections, Layer::kTracks});
    const ShownFramePtr shown = MakeShownFrame(r, 1, false);
    const cv::Mat canvas = views_.Canvas(s, *shown, OverlaySize(info_));
    overlay_->Write(canvas, r->time_s);
    if (poster_.bytes.empty() || (first_warning && !poster_warned_)) {
      poster_ = MakeImage("poster.jpg", "", canvas);
      poster_warned_ = first_warning;
    }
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
    return MakeImage("contact_sheet.jpg", title, sheet);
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

  // One warning of events.json with what the truth says of it (eval's attribution).
  struct WarningRow {
    const WarningEvent* w = nullptr;
    bool judged = false;  // a --gt folder was given
    int gt_id = -1;       // the truth object its track is on (-1: none, clutter)
    bool approaching = false;
    bool labelled = false;  // gt_objects.json says whether the object approaches
    double lead_s = NAN;    // closest approach of that object minus the warning time
  };
  std::vector<WarningRow> WarningRows(const EventsFile& ev, const ReportOutcome& out) const {
    std::vector<WarningRow> rows;
    const bool judged = out.has_eval && out.eval.real.warning_gt_ids.size() == ev.warnings.size();
    for (size_t i = 0; i < ev.warnings.size(); ++i) {
      WarningRow r;
      r.w = &ev.warnings[i];
      r.judged = judged;
      if (judged) {
        r.gt_id = out.eval.real.warning_gt_ids[i];
        for (const GtObject& g : objects_)
          if (g.id == r.gt_id) {
            r.labelled = true;
            r.approaching = g.approaching;
            if (g.approaching) r.lead_s = g.closest_time_s - r.w->time_s;
          }
        // The object's first warning: eval's lead (from events.json as written).
        if (out.eval.has_events)
          for (const ObjectEventResult& e : out.eval.events.objects)
            if (e.gt_id == r.gt_id && e.warned && e.first_warning_frame == r.w->frame)
              r.lead_s = e.time_to_closest_at_warning_s;
      }
      rows.push_back(r);
    }
    return rows;
  }
  static std::string TruthText(const WarningRow& r) {
    if (!r.judged) return "-";
    if (r.gt_id < 0) return "none: clutter (false warning)";
    std::string t = "gt " + std::to_string(r.gt_id);
    if (r.labelled) t += r.approaching ? " (approaching)" : " (not approaching: false warning)";
    return t;
  }

  // The answers, one line each, as plain text (the page and summary.json say the same).
  std::vector<std::string> Verdict(const EventsFile& ev, const ReportOutcome& out) const {
    std::vector<std::string> v;
    char b[320];
    if (out.has_eval && out.eval.has_events) {
      const EventMetrics& e = out.eval.events;
      if (e.approaching == 0) v.push_back("The truth has no approaching aircraft in this clip.");
      for (const ObjectEventResult& r : e.objects) {
        if (!r.approaching) continue;
        double closest = NAN;
        for (const GtObject& g : objects_)
          if (g.id == r.gt_id) closest = g.closest_time_s;
        const char* cls = ObjectClassName(static_cast<ObjectClass>(r.cls));
        if (r.warned)
          std::snprintf(b, sizeof b,
                        "Approaching %s gt %d: WARNED at frame %d, %.2f s before its closest "
                        "approach (%.2f s)%s.",
                        cls, r.gt_id, r.first_warning_frame, r.time_to_closest_at_warning_s,
                        closest,
                        std::isfinite(r.range_at_warning_m)
                            ? (", range then " + Fmt("%.0f", r.range_at_warning_m) + " m").c_str()
                            : "");
        else
          std::snprintf(b, sizeof b,
                        "Approaching %s gt %d: NOT WARNED (closest approach at %.2f s).", cls,
                        r.gt_id, closest);
        v.push_back(b);
      }
      std::snprintf(b, sizeof b,
                    "False warnings: %d (%.2f per minute): warned tracks on no "
                    "approaching object.",
                    e.false_warnings, e.false_warnings_per_min);
      v.push_back(b);
    } else if (out.has_eval) {
      std::snprintf(b, sizeof b,
                    "%zu warning%s: %d on a truth object, %d on clutter (false). The truth has "
                    "no approach labels (no gt_objects.json): lead time is not known.",
                    ev.warnings.size(), ev.warnings.size() == 1 ? "" : "s",
                    out.eval.real.warnings_on_objects, out.eval.real.warnings_on_clutter);
      v.push_back(b);
    } else {
      std::string ids;
      for (const WarningEvent& w : ev.warnings)
        ids += (ids.empty() ? "track #" : ", #") + std::to_string(w.track_id) + " at frame " +
               std::to_string(w.frame);
      v.push_back(ev.warnings.empty()
                      ? std::string("No warning in this clip.")
                      : std::to_string(ev.warnings.size()) + " warning" +
                            (ev.warnings.size() == 1 ? "" : "s") + " (" + ids + ").");
      v.push_back(
          "No ground truth given (--gt): whether the warnings are right, and how early, "
          "is not known.");
    }
    if (!out.complete) v.push_back("INCOMPLETE INPUT: " + out.input_note);
    return v;
  }

  // ---- Run against run (--compare) ----
  using TrackBoxes = std::map<int, std::map<int, cv::Rect2d>>;  // id -> 1-based frame -> box
  static TrackBoxes BoxesOf(const std::vector<MotRow>& rows) {
    TrackBoxes b;
    for (const MotRow& r : rows) b[r.id][r.frame] = cv::Rect2d(r.x_px, r.y_px, r.w_px, r.h_px);
    return b;
  }
  // Frames where tracks a and b have matching boxes (extended IoU >= kMatchIoU).
  static int SharedFrames(const std::map<int, cv::Rect2d>& a, const std::map<int, cv::Rect2d>& b) {
    int n = 0;
    for (const auto& [f, box] : a) {
      const auto it = b.find(f);
      if (it != b.end() && ExtendedIoU(box, it->second) >= kMatchIoU) ++n;
    }
    return n;
  }
  struct TrackBrief {
    int id = -1;
    int first = 0, last = 0, rows = 0;  // 1-based frames, tracks.csv rows
    int warned_at = 0;                  // 1-based frame of its first warning, 0 none
  };
  static std::map<int, TrackBrief> Briefs(const TrackBoxes& boxes, const EventsFile& ev) {
    std::map<int, TrackBrief> out;
    for (const auto& [id, frames] : boxes) {
      TrackBrief t;
      t.id = id;
      t.first = frames.begin()->first;
      t.last = frames.rbegin()->first;
      t.rows = static_cast<int>(frames.size());
      out[id] = t;
    }
    for (const WarningEvent& w : ev.warnings) {
      TrackBrief& t = out[w.track_id];
      t.id = w.track_id;
      if (t.warned_at == 0 || w.frame < t.warned_at) t.warned_at = w.frame;
    }
    return out;
  }
  struct Comparison {
    std::vector<std::pair<int, int>> kept;  // (this, other) warning indices of the same target
    std::vector<int> gained, lost;          // this-run / other-run warning indices
    struct TrackDiff {
      TrackBrief a, b;  // id -1: none
      std::string what;
    };
    std::vector<TrackDiff> tracks;
    std::vector<std::string> params;  // keys that differ
  };
  Comparison Compare(const EventsFile& ev) const {
    Comparison c;
    const OtherRun& o = *other_;
    for (const ParamInfo& p : ParamTable())
      if (ParamDiffers(p, o_.params, o.params)) c.params.push_back(p.key);
    const TrackBoxes ba = BoxesOf(my_tracks_), bb = BoxesOf(o.tracks);
    static const std::map<int, cv::Rect2d> kNone;
    auto boxes = [](const TrackBoxes& t, int id) -> const std::map<int, cv::Rect2d>& {
      const auto it = t.find(id);
      return it == t.end() ? kNone : it->second;
    };
    std::vector<bool> used(o.events.warnings.size(), false);
    for (size_t i = 0; i < ev.warnings.size(); ++i) {
      int best = -1, most = 0;
      for (size_t j = 0; j < o.events.warnings.size(); ++j) {
        if (used[j]) continue;
        const int n = SharedFrames(boxes(ba, ev.warnings[i].track_id),
                                   boxes(bb, o.events.warnings[j].track_id));
        if (n > most) {
          most = n;
          best = static_cast<int>(j);
        }
      }
      if (best >= 0) {
        used[static_cast<size_t>(best)] = true;
        c.kept.emplace_back(static_cast<int>(i), best);
      } else {
        c.gained.push_back(static_cast<int>(i));
      }
    }
    for (size_t j = 0; j < used.size(); ++j)
      if (!used[j]) c.lost.push_back(static_cast<int>(j));
    // Tracks: the notable ones of either run (warned, or >= kNotableMinFrames rows), each with
    // the other run's track sharing the most frames; listed when they differ.
    const auto ta = Briefs(ba, ev), tb = Briefs(bb, o.events);
    auto notable = [](const TrackBrief& t) {
      return t.warned_at > 0 || t.rows >= kNotableMinFrames;
    };
    std::set<int> matched_b;
    for (const auto& [id, a] : ta) {
      if (!notable(a)) continue;
      int best = -1, most = 0;
      for (const auto& [jd, b] : tb) {
        const int n = SharedFrames(boxes(ba, id), boxes(bb, jd));
        if (n > most) {
          most = n;
          best = jd;
        }
      }
      Comparison::TrackDiff d;
      d.a = a;
      if (best < 0) {
        d.what = "only in this run";
      } else {
        d.b = tb.at(best);
        matched_b.insert(best);
        if ((a.warned_at > 0) != (d.b.warned_at > 0))
          d.what = a.warned_at > 0 ? "warned in this run only" : "warned in the other run only";
        else if (a.warned_at != d.b.warned_at)
          d.what = "first warning " + std::to_string(a.warned_at - d.b.warned_at) + " frames " +
                   (a.warned_at < d.b.warned_at ? "earlier" : "later");
        else if (std::abs(a.rows - d.b.rows) * 5 > std::max(a.rows, d.b.rows))
          d.what =
              "length " + std::to_string(a.rows) + " vs " + std::to_string(d.b.rows) + " frames";
        else
          continue;  // the same track, much the same
      }
      c.tracks.push_back(d);
    }
    for (const auto& [jd, b] : tb) {
      if (!notable(b) || matched_b.count(jd)) continue;
      bool in_a = false;
      for (const auto& [id, a] : ta) in_a = in_a || SharedFrames(boxes(ba, id), boxes(bb, jd)) > 0;
      if (in_a) continue;
      Comparison::TrackDiff d;
      d.b = b;
      d.what = "only in the other run";
      c.tracks.push_back(d);
    }
    return c;
  }
  // Side-by-side numbers of a run: (label, value text).
  static std::vector<std::pair<std::string, std::string>> RunNumbers(const EventsFile& ev,
                                                                     int tracks, bool has_eval,
                                                                     const RunEvaluation& e) {
    std::vector<std::pair<std::string, std::string>> v;
    v.emplace_back("warnings", std::to_string(ev.warnings.size()));
    v.emplace_back("tracks (tracks.csv ids)", std::to_string(tracks));
    if (has_eval && e.has_events) {
      const SuiteScore s = ScoreSyntheticRun(e);
      v.emplace_back("approaching aircraft warned", s.WarnedText());
      v.emplace_back("lead before closest approach (s, shortest)", Fmt("%.2f", s.lead_time_s));
      v.emplace_back("false warnings", std::to_string(s.false_warnings));
    } else if (has_eval) {
      v.emplace_back("warnings on a truth object", std::to_string(e.real.warnings_on_objects));
      v.emplace_back("false warnings (on clutter)", std::to_string(e.real.warnings_on_clutter));
    }
    if (has_eval) {
      v.emplace_back("MOTA", Fmt("%.3f", e.mot.mota));
      v.emplace_back("IDF1", Fmt("%.3f", e.mot.idf1));
    }
    return v;
  }

  std::string SummaryJson(const TrackRun& run, const std::string& sha256, double pass_s,
                          const ReportOutcome& out, const std::vector<const Image*>& images,
                          std::vector<std::string>* file_list) const {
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
                  {"codec", info_.codec},
                  {"complete", out.complete},
                  {"truncated", run.truncated},
                  {"declared_frames", run.declared_frames},
                  {"note", out.input_note},
                  {"notes", out.notes}};
    j["params_source"] = o_.params_source;
    j["params"] = ParamsToJson(o_.params);
    j["params_changed"] = ChangedParams();
    j["verdict"] = Verdict(run.recorder.events, out);
    const nlohmann::json events = nlohmann::json::parse(FormatEventsJson(run.recorder.events));
    nlohmann::json warnings = events.value("warnings", nlohmann::json::array());
    const std::vector<WarningRow> wr = WarningRows(run.recorder.events, out);
    for (size_t i = 0; i < wr.size() && i < warnings.size(); ++i) {
      if (!wr[i].judged) continue;
      warnings[i]["truth_object"] =
          wr[i].gt_id >= 0 ? nlohmann::json(wr[i].gt_id) : nlohmann::json();
      warnings[i]["lead_before_closest_s"] = Num(wr[i].lead_s);
    }
    j["warnings"] = warnings;
    j["track_count"] = static_cast<int>(tracks_.size());
    nlohmann::json tracks = nlohmann::json::array();
    for (const TrackRow* r : SortedRows()) tracks.push_back(TrackJson(*r));
    j["tracks"] = tracks;
    j["timings"] = Timings();
    j["wall_s"] = {{"pass", pass_s}, {"drawing_in_pass", render_s_}};
    j["key_frames"] = {{"held_peak", held_peak_},
                       {"held_limit", o_.max_held_key_frames},
                       {"tracks_released", released_tracks_}};
    if (out.has_eval) j["eval"] = nlohmann::json::parse(RunEvaluationJson(out.eval));
    if (other_ != nullptr) {
      const Comparison c = Compare(run.recorder.events);
      nlohmann::json cj;
      cj["source"] = other_->source;
      cj["params_source"] = other_->params_source;
      cj["params_differ"] = c.params;
      auto warn = [](const WarningEvent& w) {
        return nlohmann::json{{"track_id", w.track_id}, {"frame", w.frame}, {"time_s", w.time_s}};
      };
      nlohmann::json kept = nlohmann::json::array(), gained = nlohmann::json::array(),
                     lost = nlohmann::json::array();
      for (const auto& [a, b] : c.kept)
        kept.push_back({{"this", warn(run.recorder.events.warnings[static_cast<size_t>(a)])},
                        {"other", warn(other_->events.warnings[static_cast<size_t>(b)])}});
      for (int a : c.gained)
        gained.push_back(warn(run.recorder.events.warnings[static_cast<size_t>(a)]));
      for (int b : c.lost) lost.push_back(warn(other_->events.warnings[static_cast<size_t>(b)]));
      cj["warnings_kept"] = kept;
      cj["warnings_gained"] = gained;
      cj["warnings_lost"] = lost;
      nlohmann::json side = nlohmann::json::object();
      const auto na = RunNumbers(run.recorder.events, static_cast<int>(BoxesOf(my_tracks_).size()),
                                 out.has_eval, out.eval);
      const auto nb = RunNumbers(other_->events, static_cast<int>(BoxesOf(other_->tracks).size()),
                                 other_->has_eval, other_->eval);
      for (size_t i = 0; i < na.size() && i < nb.size(); ++i)
        side[na[i].first] = {{"this", na[i].second}, {"other", nb[i].second}};
      cj["numbers"] = side;
      j["compare"] = cj;
    }
    std::vector<std::string>& files = *file_list;
    files = {"index.html", "summary.json", "tracks.csv", "events.json", "frames.csv"};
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
           std::to_string(im.size.width) + "\" src=\"data:" + im.Mime() + ";base64," +
           Base64(im.bytes) + "\"><figcaption>" + HtmlEscape(im.title) + " <span class=\"file\">(" +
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
    const EventsFile& ev = run.recorder.events;
    std::string h;
    h.reserve(1 << 20);
    h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>aerowatch "
         "report: " +
         HtmlEscape(title) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;background:#16181b;color:#ddd;margin:24px;max-width:1280px}\n"
         "h1,h2{color:#fff}h2{border-bottom:1px solid #444;padding-bottom:4px;margin-top:36px}\n"
         "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #444;padding:3px 8px;"
         "text-align:left;font-size:13px}th{background:#25282c}\n"
         "tr.changed td{background:#4a3a12;color:#fff}tr.stage td{background:#223;color:#9cf;"
         "font-weight:bold}tr.false td{background:#4a1c1c;color:#fff}\n"
         "figure{display:inline-block;margin:6px 10px 14px 0;vertical-align:top}"
         "img,video{max-width:100%;height:auto;border:1px solid #333}\n"
         "figcaption{font-size:13px;color:#bbb;max-width:960px}.file{color:#777}\n"
         ".warn{color:#ff6b5a;font-weight:bold}.ok{color:#7c7}nav a{color:#9cf;margin-right:12px}\n"
         ".verdict{font-size:17px;background:#1f2a22;border-left:5px solid #7c7;padding:8px 14px;"
         "margin:12px 0}.verdict.bad{background:#2e1d1d;border-color:#ff6b5a}.verdict p{margin:5px "
         "0}"
         "\n.alert{background:#5a1d12;color:#fff;padding:8px 14px;font-weight:bold}"
         "dl.gloss dt{font-weight:bold;color:#fff;float:left;clear:left;width:150px}"
         "dl.gloss dd{margin:0 0 6px 160px;font-size:14px}\n"
         "</style></head><body>\n";
    h += "<h1>aerowatch report: " + HtmlEscape(title) + "</h1>\n";
    h += "<nav><a href=\"#verdict\">verdict</a><a href=\"#warnings\">warnings</a>" +
         std::string(other_ ? "<a href=\"#compare\">compare</a>" : "") +
         (overlay_ ? "<a href=\"#video\">video</a>" : "") +
         "<a href=\"#timeline\">timeline</a><a href=\"#probability\">probability</a>"
         "<a href=\"#tracks\">tracks</a><a href=\"#contact-sheet\">contact sheet</a>"
         "<a href=\"#summary\">summary</a><a href=\"#timings\">timings</a>"
         "<a href=\"#parameters\">parameters</a><a href=\"#glossary\">glossary</a></nav>\n";

    // Answers first.
    if (!out.complete)
      h += "<p class=\"alert\" id=\"incomplete\">Incomplete input: " + HtmlEscape(out.input_note) +
           "</p>\n";
    for (const std::string& note : out.notes)
      h += "<p class=\"input-note\">Note: " + HtmlEscape(note) + "</p>\n";
    const std::vector<std::string> verdict = Verdict(ev, out);
    bool bad = !out.complete;
    for (const std::string& line : verdict)
      bad = bad || line.find("NOT WARNED") != std::string::npos ||
            (line.rfind("False warnings: ", 0) == 0 && line.rfind("False warnings: 0 ", 0) != 0);
    h += std::string("<div id=\"verdict\" class=\"verdict") + (bad ? " bad" : "") + "\">\n";
    for (const std::string& line : verdict) h += "<p>" + HtmlEscape(line) + "</p>\n";
    h += "</div>\n";

    char buf[200];
    h += "<h2 id=\"warnings\">Warnings</h2>\n";
    const std::vector<WarningRow> wr = WarningRows(ev, out);
    if (wr.empty()) {
      h += "<p>No warning in this clip.</p>\n";
    } else {
      h += "<table id=\"warnings-table\"><tr><th>track</th><th>frame</th><th>time (s)</th>"
           "<th>p</th><th>&tau; (s)</th><th>box (x, y, w, h px)</th><th>truth object</th>"
           "<th>lead before closest approach (s)</th></tr>\n";
      for (const WarningRow& r : wr) {
        const WarningEvent& w = *r.w;
        std::snprintf(buf, sizeof buf, "%.0f, %.0f, %.0f, %.0f", w.box_px.x, w.box_px.y,
                      w.box_px.width, w.box_px.height);
        const bool false_warning = r.judged && (r.gt_id < 0 || (r.labelled && !r.approaching));
        h += std::string("<tr class=\"") + (false_warning ? "false" : "changed") +
             "\"><td><a href=\"#track-" + std::to_string(w.track_id) + "\">#" +
             std::to_string(w.track_id) + "</a></td><td>" + std::to_string(w.frame) + "</td><td>" +
             Fmt("%.2f", w.time_s) + "</td><td>" + Fmt("%.2f", w.probability) + "</td><td>" +
             Fmt("%.1f", w.ttc_s) + "</td><td>" + buf + "</td><td>" + HtmlEscape(TruthText(r)) +
             "</td><td>" + (r.judged ? Fmt("%.2f", r.lead_s) : "-") + "</td></tr>\n";
      }
      h += "</table>\n";
      if (!out.has_eval)
        h += "<p>No ground truth (--gt): the truth object and lead time are not known.</p>\n";
    }
    for (const Image& im : films_) h += Img(im);

    if (other_ != nullptr) h += CompareHtml(run, out);

    if (overlay_)
      h += "<h2 id=\"video\">The clip with the detections and tracks</h2>\n<figure><video "
           "controls muted preload=\"metadata\" src=\"overlay.mp4\" width=\"" +
           std::to_string(OverlaySize(info_).width) + "\" poster=\"data:image/jpeg;base64," +
           Base64(poster_.bytes) +
           "\"></video><figcaption>overlay.mp4 (beside this page): detections (cyan) and track "
           "rectangles (red current, yellow previous, green Kalman) burned in, the warning "
           "banner when a track warns</figcaption></figure>\n";

    h += "<h2 id=\"timeline\">Timeline</h2>\n" + Img(timeline_);
    h += "<h2 id=\"probability\">" + HtmlEscape(PlottedSeries(o_.params)) + "</h2>\n" + Img(plot_);
    if (plot_all_)
      h += "<details><summary>all " + std::to_string(history_.tracks.size()) +
           " tracks</summary>\n" + Img(*plot_all_) + "</details>\n";

    h += "<h2 id=\"stages\">The stages at each first warning</h2>\n";
    if (strips_.empty()) h += "<p>No warning in this clip.</p>\n";
    for (const Image& im : strips_) h += Img(im);

    h += "<h2 id=\"tracks\">Tracks</h2>\n";
    h += "<p>Key frames with every layer: features (blue kept, green new, red discarded), flow, "
         "difference heat map, masks (orange before, magenta after morphology), detections (cyan), "
         "track rectangles (yellow previous, red current, green Kalman)" +
         std::string(truth_.empty() ? "" : ", ground truth (white)") + ".</p>\n";
    h += "<table><tr><th>track</th><th>first</th><th>last</th><th>frames</th><th>p max</th>"
         "<th>area growth</th><th>&tau; (s)</th><th>warned at</th></tr>\n";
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
           std::to_string(rows_.size()) + " tracks (" +
           (undrawn_warned_ > 0 ? "the first " + std::to_string(o_.max_warned_key_tracks) +
                                      " warned tracks to end, with their filmstrips"
                                : std::string("every warned track")) +
           ", then the first " + std::to_string(kMaxKeyTracks) + " to end).</p>\n";

    h += "<h2 id=\"contact-sheet\">Contact sheet</h2>\n";
    if (sheet_image_) h += Img(*sheet_image_);

    h += "<h2 id=\"summary\">Summary</h2>\n<table>\n";
    auto row = [&](const std::string& k, const std::string& v) {
      h += "<tr><th>" + HtmlEscape(k) + "</th><td>" + v + "</td></tr>\n";
    };
    row("video", HtmlEscape(o_.video));
    row("SHA-256", "<code>" + sha256 + "</code>");
    std::snprintf(buf, sizeof buf, "%d frames, %dx%d, %.3f fps, %s", out.frames, info_.width_px,
                  info_.height_px, info_.fps, info_.codec.c_str());
    row("clip", HtmlEscape(buf) +
                    (out.complete ? std::string() : " <span class=\"warn\">(incomplete)</span>"));
    row("parameters", HtmlEscape(o_.params_source) + " (" + std::to_string(ChangedParams().size()) +
                          " changed from default)");
    row("tool", std::string("aerowatch ") + AW_VERSION);
    row("warnings", ev.warnings.empty()
                        ? std::string("<span class=\"ok\">none</span>")
                        : "<span class=\"warn\">" + std::to_string(ev.warnings.size()) + "</span>");
    row("tracks", std::to_string(tracks_.size()) + " in all, " + std::to_string(rows_.size()) +
                      " shown (warned, or with a tracks.csv row and at least " +
                      std::to_string(kNotableMinFrames) + " frames)");
    h += "</table>\n";
    if (out.has_eval) {
      h += "<h3 id=\"evaluation\">Against the ground truth (" + HtmlEscape(o_.gt_dir) + ")</h3>\n";
      h += EvalHtml(out);
    }

    h += "<h2 id=\"timings\">Stage timings (ms per frame, in pipeline order)</h2>\n<table><tr>"
         "<th>stage</th><th>mean</th><th>median</th><th>p95</th><th>max</th></tr>\n";
    const nlohmann::json t = Timings();
    for (const Stage& st : Stages()) {
      const nlohmann::json& v = t[st.name];
      if (v.is_null()) continue;
      h += "<tr><td>" + std::string(st.name) + "</td><td>" + Fmt("%.2f", v.value("mean_ms", NAN)) +
           "</td><td>" + Fmt("%.2f", v.value("median_ms", NAN)) + "</td><td>" +
           Fmt("%.2f", v.value("p95_ms", NAN)) + "</td><td>" + Fmt("%.2f", v.value("max_ms", NAN)) +
           "</td></tr>\n";
    }
    h += "</table>\n";

    h += "<h2 id=\"parameters\">Parameters</h2>\n<p>Rows marked <b>(changed)</b> differ from the "
         "defaults.</p>\n" +
         ParamsHtml();
    h += GlossaryHtml();
    h += "<h2 id=\"files\">Files</h2>\n<p>Beside this page: summary.json, tracks.csv, "
         "events.json, frames.csv (as <code>aerowatch track</code> writes them)" +
         std::string(overlay_ ? ", overlay.mp4" : "") + (out.has_eval ? ", eval.json" : "") +
         (other_ && other_->from_params_file ? ", compare/ (the other run's files)" : "") +
         " and every image above (PNG plots, JPEG frames).</p>\n";
    h += "</body></html>\n";
    return h;
  }

  static std::string GlossaryHtml() {
    return "<h2 id=\"glossary\">Glossary</h2>\n<dl class=\"gloss\">\n"
           "<dt>p</dt><dd>approach probability of a track: the sigmoid of its accumulated "
           "log-likelihood of approaching (paper &sect;III). The paper's decision warns when p "
           "is over its threshold; the collision decision weighs p as evidence that the track "
           "is an aircraft.</dd>\n"
           "<dt>&tau; (tau)</dt><dd>time to closest approach from the track's collision filter "
           "(s): its box's size and bearing in a frame that does not turn with the "
           "camera.</dd>\n"
           "<dt>lead</dt><dd>time from a warning to the truth object's closest approach (s); "
           "larger is earlier.</dd>\n"
           "<dt>false warning</dt><dd>a warning whose track is on no approaching truth object "
           "(clutter, or an object that does not approach).</dd>\n"
           "<dt>extended IoU</dt><dd>intersection over union after growing boxes under 100 "
           "px&sup2; about their centre to 100 px&sup2;; a track box matches a truth box at 0.2 "
           "or more.</dd>\n"
           "<dt>MOTA</dt><dd>1 &minus; (misses + false boxes + ID switches) / truth boxes; 1 is "
           "perfect, below 0 when there are more errors than truth boxes.</dd>\n"
           "<dt>IDF1</dt><dd>share of boxes whose track is the one assigned to that truth object "
           "over the whole clip: 2 IDTP / (truth boxes + track boxes).</dd>\n"
           "<dt>ID switch</dt><dd>a truth object matched by another track id than at its last "
           "match.</dd>\n"
           "<dt>area growth</dt><dd>last detection box area over the first.</dd>\n"
           "</dl>\n";
  }

  std::string CompareHtml(const TrackRun& run, const ReportOutcome& out) const {
    const OtherRun& o = *other_;
    const EventsFile& ev = run.recorder.events;
    const Comparison c = Compare(ev);
    std::string h = "<h2 id=\"compare\">Against the other run: " + HtmlEscape(o.label) + "</h2>\n";
    h += "<table id=\"compare-numbers\"><tr><th></th><th>this run</th><th>other run</th></tr>\n";
    const auto na =
        RunNumbers(ev, static_cast<int>(BoxesOf(my_tracks_).size()), out.has_eval, out.eval);
    const auto nb =
        RunNumbers(o.events, static_cast<int>(BoxesOf(o.tracks).size()), o.has_eval, o.eval);
    for (size_t i = 0; i < na.size() && i < nb.size(); ++i)
      h += std::string("<tr") + (na[i].second != nb[i].second ? " class=\"changed\"" : "") +
           "><th>" + HtmlEscape(na[i].first) + "</th><td>" + HtmlEscape(na[i].second) +
           "</td><td>" + HtmlEscape(nb[i].second) + "</td></tr>\n";
    h += "<tr><th>parameters</th><td>" + HtmlEscape(o_.params_source) + "</td><td>" +
         HtmlEscape(o.params_source) + "</td></tr>\n</table>\n";
    if (timeline_compare_) h += Img(*timeline_compare_);

    h += "<h3>Parameters that differ</h3>\n";
    if (c.params.empty()) {
      h += "<p>None: both runs have the same parameters.</p>\n";
    } else {
      h += "<table id=\"compare-params\"><tr><th>parameter</th><th>this run</th><th>other "
           "run</th></tr>\n";
      for (const ParamInfo& p : ParamTable())
        if (std::find(c.params.begin(), c.params.end(), p.key) != c.params.end())
          h += "<tr class=\"changed\"><td>" + HtmlEscape(p.key) + "</td><td>" +
               HtmlEscape(FormatParamValue(p, p.get(o_.params))) + "</td><td>" +
               HtmlEscape(FormatParamValue(p, p.get(o.params))) + "</td></tr>\n";
      h += "</table>\n";
    }

    h += "<h3>Warnings gained and lost</h3>\n<p>Two warnings are of the same target when their "
         "tracks' boxes match (extended IoU &ge; 0.2) in at least one frame.</p>\n";
    auto wtext = [](const WarningEvent& w) {
      return "#" + std::to_string(w.track_id) + " at frame " + std::to_string(w.frame) + " (" +
             Fmt("%.2f", w.time_s) + " s)";
    };
    h += "<table id=\"compare-warnings\"><tr><th>change</th><th>this run</th><th>other "
         "run</th></tr>\n";
    for (int a : c.gained)
      h += "<tr class=\"changed\"><td>gained</td><td>" +
           HtmlEscape(wtext(ev.warnings[static_cast<size_t>(a)])) + "</td><td>-</td></tr>\n";
    for (int b : c.lost)
      h += "<tr class=\"false\"><td>lost</td><td>-</td><td>" +
           HtmlEscape(wtext(o.events.warnings[static_cast<size_t>(b)])) + "</td></tr>\n";
    for (const auto& [a, b] : c.kept) {
      const WarningEvent& wa = ev.warnings[static_cast<size_t>(a)];
      const WarningEvent& wb = o.events.warnings[static_cast<size_t>(b)];
      const std::string what = wa.frame == wb.frame
                                   ? std::string("same frame")
                                   : std::to_string(std::abs(wa.frame - wb.frame)) + " frames " +
                                         (wa.frame < wb.frame ? "earlier here" : "later here");
      h += "<tr><td>kept, " + what + "</td><td>" + HtmlEscape(wtext(wa)) + "</td><td>" +
           HtmlEscape(wtext(wb)) + "</td></tr>\n";
    }
    if (c.gained.empty() && c.lost.empty() && c.kept.empty())
      h += "<tr><td colspan=\"3\">no warning in either run</td></tr>\n";
    h += "</table>\n";

    h += "<h3>Tracks that differ</h3>\n<p>Tracks warned or at least " +
         std::to_string(kNotableMinFrames) +
         " frames long in either run, with the other run's track sharing the most frames; "
         "those that are much the same are left out.</p>\n";
    auto ttext = [](const TrackBrief& t) {
      if (t.id < 0) return std::string("-");
      return "#" + std::to_string(t.id) + " frames " + std::to_string(t.first) + "-" +
             std::to_string(t.last) +
             (t.warned_at > 0 ? ", warned at " + std::to_string(t.warned_at) : std::string());
    };
    if (c.tracks.empty()) {
      h += "<p>No track differs.</p>\n";
    } else {
      h += "<table id=\"compare-tracks\"><tr><th>this run</th><th>other run</th><th>difference"
           "</th></tr>\n";
      constexpr size_t kMaxRows = 40;
      for (size_t i = 0; i < c.tracks.size() && i < kMaxRows; ++i)
        h += "<tr><td>" + HtmlEscape(ttext(c.tracks[i].a)) + "</td><td>" +
             HtmlEscape(ttext(c.tracks[i].b)) + "</td><td>" + HtmlEscape(c.tracks[i].what) +
             "</td></tr>\n";
      if (c.tracks.size() > kMaxRows)
        h += "<tr><td colspan=\"3\">... and " + std::to_string(c.tracks.size() - kMaxRows) +
             " more (summary.json has the warnings; tracks.csv of both runs the rest)</td></tr>\n";
      h += "</table>\n";
    }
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
  std::vector<GtObject> objects_;
  bool has_objects_ = false;
  OtherRun* other_ = nullptr;
  int frames_seen_ = 0;
  ClipHistory history_;
  std::map<int, TrackSummary> tracks_;
  std::map<int, TrackKeys> keys_;
  std::map<int, int> deleted_at_;  // id -> frame (0-based) of its deletion, not yet finished
  std::vector<TrackRow> rows_;
  int drawn_tracks_ = 0;
  int drawn_warned_ = 0;                  // warned tracks drawn (at most max_warned_key_tracks)
  int undrawn_warned_ = 0;                // warned tracks beyond that
  std::vector<const FrameResult*> held_;  // LimitHeldFrames' scratch
  size_t held_peak_ = 0;                  // most distinct frames held at once (before the limit)
  int released_tracks_ = 0;               // tracks that gave up their frames
  std::vector<Image> key_images_;
  std::vector<Image> strips_;
  std::vector<cv::Mat> sheet_;
  std::optional<Image> sheet_image_;
  Image plot_, timeline_;
  std::optional<Image> plot_all_, timeline_compare_;
  int plot_tracks_ = 0;
  std::vector<Image> films_;       // per warned track: the zoomed filmstrip
  Image poster_;                   // inlined in the <video> tag only (no file)
  bool poster_warned_ = false;     // poster_ is a first-warning frame
  std::set<int> on_truth_;         // track ids whose detection matched a truth box somewhere
  std::vector<MotRow> my_tracks_;  // this run's tracks.csv (after Commit)
  RunMarks marks_;
  std::unique_ptr<VideoWriter> overlay_;
  double render_s_ = 0;
  std::array<DurationStats, kStageCount> timings_;
};

}  // namespace

ReportOutcome WriteReport(const ReportOptions& o, const TargetFactory& make_target,
                          const ReportProgress& progress) {
  const auto t0 = Clock::now();
  // Every input before anything is written or computed.
  VideoInfo info;
  {
    const VideoSource probe(o.video);  // names a missing or bad video
    info = probe.info();
  }
  TruthInput truth;
  if (!o.gt_dir.empty()) truth = CheckTruthDir(o.gt_dir);
  const std::string sha256 = Sha256FileHex(o.video);
  std::optional<OtherRun> other;
  if (!o.compare.empty()) other = CheckCompare(o.compare, sha256, o.gt_dir);
  EnsureOutputDir(o.out_dir);
  std::unique_ptr<RenderTarget> target =
      make_target(ReportBuilder::FramebufferFor(info, o.write_video));
  ReportBuilder builder(o, info, target.get(), std::move(truth), other ? &*other : nullptr);
  if (o.write_video) builder.OpenOverlay(o.out_dir + "/overlay.mp4");
  // tracks.csv, frames.csv stream into temporary names during the pass (no rows kept).
  TrackOutputWriter tracks(o.out_dir, /*log=*/false);
  TrackRun run;
  run.tbd_maps = o.params.tbd.enabled;  // the warning strips show the channel's grids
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
  out.notes = run.notes;
  if (broke) {
    out.complete = false;
    out.input_note = std::string(broke->what()) + " (stopped after frame " +
                     std::to_string(run.batch.frames_done) + "; this report covers frames 1-" +
                     std::to_string(run.batch.frames_done) + ")";
  } else if (run.truncated) {
    out.complete = false;
    out.input_note = TruncatedMessage(o.video, run.batch.frames_done, run.declared_frames);
  }
  if (other && other->from_params_file) {
    // The other run: the same clip tracked with the compare parameters, files only.
    const std::string cdir = o.out_dir + "/compare";
    EnsureOutputDir(cdir);
    TrackOutputWriter ctracks(cdir, /*log=*/false);
    TrackRun crun;
    crun.on_row = [&](const FrameRow& row, const TrackFrame& tf) { ctracks.Add(row, tf); };
    try {
      RunTrackOnVideo(o.video, other->params, &crun, progress);
    } catch (const Error&) {
      if (crun.batch.frames_done == 0 || !ctracks.writable()) throw;
    }
    ctracks.Commit(crun.recorder.events);
    LoadRunFolder(cdir, &*other);
    if (!o.gt_dir.empty()) {
      other->eval = EvaluateRunDirs(o.gt_dir, cdir);
      other->has_eval = true;
      WriteFileAtomic(cdir + "/eval.json", RunEvaluationJson(other->eval));
    }
  }
  builder.WriteFiles(o.out_dir, run, &tracks, sha256, pass_s, &out);
  if (other) {
    out.compared = true;
    out.other_warnings = static_cast<int>(other->events.warnings.size());
    out.other_has_eval = other->has_eval;
    out.other_eval = other->eval;
  }
  out.total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (broke)
    throw Error(broke->code() == ExitCode::kInputError ? ExitCode::kPartial : broke->code(),
                out.input_note + "; report in " + o.out_dir);
  if (!out.complete) throw Error(ExitCode::kPartial, out.input_note + "; report in " + o.out_dir);
  return out;
}

std::vector<SuiteEntry> WriteReportSuite(const std::string& out_dir, const Params& params,
                                         const std::string& params_source,
                                         const std::vector<std::string>& only,
                                         const TargetFactory& make_target,
                                         const std::function<void(const std::string&)>& on_scenario,
                                         const ReportProgress& progress,
                                         const std::string& compare) {
  const std::string scen_dir = BundledScenarioDir();
  const std::vector<std::string> files = ListScenarioFiles(scen_dir, only);
  if (files.empty()) throw Error(ExitCode::kInputError, scen_dir + ": no scenario to report on");
  if (!compare.empty()) {
    std::error_code ec;
    if (!fs::is_regular_file(compare, ec))
      throw Error(ExitCode::kInputError,
                  compare + ": no such parameter file (report-suite --compare takes one)");
    (void)LoadParamsFile(compare);  // names a bad file before any scenario is rendered
  }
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
    ro.compare = compare;
    e.outcome = WriteReport(ro, make_target, progress);
    e.report = e.name + "/index.html";
    e.score = ScoreSyntheticRun(e.outcome.eval);
    if (e.outcome.other_has_eval) e.other_score = ScoreSyntheticRun(e.outcome.other_eval);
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
    if (!compare.empty()) {
      const SuiteScore& o = e.other_score;
      j.back()["other"] = {{"approaching_warned", o.approaching_warned},
                           {"lead_time_s", Num(o.lead_time_s)},
                           {"false_warnings", o.false_warnings},
                           {"warnings", e.outcome.other_warnings}};
    }
  }
  h += "</table>\n";
  if (!compare.empty()) {
    h += "<h2 id=\"compare\">Against the parameters " + HtmlEscape(compare) +
         "</h2>\n<p>Each scenario tracked again with them; each report has the details (warnings "
         "gained and lost, tracks that differ).</p>\n<table id=\"suite-compare\"><tr>"
         "<th rowspan=\"2\">scenario</th><th colspan=\"2\">warned?</th><th colspan=\"2\">lead "
         "time (s)</th><th colspan=\"2\">false warnings</th><th colspan=\"2\">warnings</th></tr>"
         "<tr><th>this</th><th>other</th><th>this</th><th>other</th><th>this</th><th>other</th>"
         "<th>this</th><th>other</th></tr>\n";
    for (const SuiteEntry& e : entries) {
      const SuiteScore &a = e.score, &b = e.other_score;
      auto cell = [](const std::string& x, const std::string& y) {
        const std::string attr = x != y ? " class=\"warn\"" : "";
        return "<td" + attr + ">" + HtmlEscape(x) + "</td><td" + attr + ">" + HtmlEscape(y) +
               "</td>";
      };
      h += "<tr><td><a href=\"" + HtmlEscape(e.report) + "#compare\">" + HtmlEscape(e.name) +
           "</a></td>" + cell(a.WarnedText(), b.WarnedText()) +
           cell(Fmt("%.2f", a.lead_time_s), Fmt("%.2f", b.lead_time_s)) +
           cell(std::to_string(a.false_warnings), std::to_string(b.false_warnings)) +
           cell(std::to_string(e.outcome.warnings), std::to_string(e.outcome.other_warnings)) +
           "</tr>\n";
    }
    h += "</table>\n";
  }
  h += "</body></html>\n";
  WriteFileAtomic(out_dir + "/index.html", h);
  WriteFileAtomic(
      out_dir + "/suite.json",
      nlohmann::json{{"aerowatch_report_suite", 1}, {"version", AW_VERSION}, {"scenarios", j}}.dump(
          2) +
          "\n");
  return entries;
}

}  // namespace aw::ui
