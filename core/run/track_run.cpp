#include "core/run/track_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/video/video_params.hpp"
#include "core/video/video_source.hpp"

namespace aw {

int AddTrackRows(const TrackFrame& f, std::vector<MotRow>* rows) {
  int shown = 0;
  for (const TrackReport& t : f.tracks) {
    if (!t.shown) continue;
    ++shown;
    MotRow r;
    r.frame = f.frame_index + 1;
    r.id = t.id;
    r.x_px = t.kalman_box_px.x;
    r.y_px = t.kalman_box_px.y;
    r.w_px = t.kalman_box_px.width;
    r.h_px = t.kalman_box_px.height;
    r.conf = t.probability;
    r.cls = -1;
    r.visibility = -1;
    rows->push_back(r);
  }
  return shown;
}

void AddWarningEvents(const TrackFrame& f, EventsFile* events) {
  for (const TrackReport& t : f.tracks)
    for (int id : f.new_warning_ids) {
      if (id != t.id) continue;
      WarningEvent w;
      w.track_id = t.id;
      w.frame = f.frame_index + 1;
      w.time_s = f.time_s;
      w.probability = t.probability;
      w.box_px = t.kalman_box_px;
      w.ttc_s = t.ttc_s;
      events->warnings.push_back(w);
    }
}

void AppendTrackLog(const TrackFrame& f, std::string* log_csv) {
  auto num = [](double v) {
    if (!std::isfinite(v)) return std::string();
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  for (const TrackReport& t : f.tracks) {
    const cv::Rect2d& b = t.has_detection ? t.detection_box_px : t.kalman_box_px;
    char line[160];
    std::snprintf(line, sizeof line, "%d,%d,%s,%d,%.1f,%.1f,%.1f,%.1f,", f.frame_index + 1, t.id,
                  TrackStateName(t.state), t.has_detection ? 1 : 0, b.x, b.y, b.width, b.height);
    *log_csv += line;
    *log_csv += num(t.probability) + "," + num(t.log_likelihood) + "," + (t.warning ? "1" : "0") +
                "," + num(t.show_hit_ratio) + "," + (t.detection_weak ? "1" : "0") + "," +
                t.warning_blocked_by + "," + num(t.ttc_s) + "," + num(t.ttc_sigma_s) + "," +
                num(t.miss_sizes) + "," + num(t.miss_sigma_sizes) + "," + num(t.p_collision) + "," +
                num(t.p_warn) + "," + TrackLogChannel(t) + "\n";
  }
}

const char* TrackLogChannel(const TrackReport& t) {
  if (!t.has_detection) return "";
  if (t.detection_tbd) return "tbd";
  return t.detection_weak ? "weak" : "difference";
}

std::string FormatTrackFrameRow(const FrameRow& row, int tracks, int warnings) {
  char buf[48];
  std::snprintf(buf, sizeof buf, ",%d,%d\n", tracks, warnings);
  return FormatFrameRow(row) + buf;
}

void TrackRecorder::Add(const TrackFrame& f) {
  const int shown = AddTrackRows(f, &rows);
  AddWarningEvents(f, &events);
  if (keep_log) {
    if (log_csv.empty()) log_csv = kTrackLogHeader;
    AppendTrackLog(f, &log_csv);
  }
  tracks_per_frame.push_back(shown);
  warnings_per_frame.push_back(f.warnings);
}

std::string FormatTrackFramesCsv(const std::vector<FrameRow>& frames, const TrackRecorder& rec) {
  std::string out = std::string(kFramesCsvHeader) + ",tracks,warnings\n";
  out.reserve(frames.size() * 300 + 400);
  for (size_t i = 0; i < frames.size(); ++i) {
    const int t = i < rec.tracks_per_frame.size() ? rec.tracks_per_frame[i] : 0;
    const int w = i < rec.warnings_per_frame.size() ? rec.warnings_per_frame[i] : 0;
    out += FormatTrackFrameRow(frames[i], t, w);
  }
  return out;
}

TrackOutputWriter::TrackOutputWriter(const std::string& dir, bool log)
    : dir_(dir),
      tracks_csv_(std::make_unique<AtomicFileWriter>(dir + "/tracks.csv")),
      frames_csv_(std::make_unique<AtomicFileWriter>(dir + "/frames.csv")) {
  frames_csv_->Append(std::string(kFramesCsvHeader) + ",tracks,warnings\n");
  if (log) {
    log_csv_ = std::make_unique<AtomicFileWriter>(dir + "/track_log.csv");
    log_csv_->Append(kTrackLogHeader);
  }
}

TrackOutputWriter::~TrackOutputWriter() = default;

void TrackOutputWriter::Add(const FrameRow& row, const TrackFrame& tf) {
  rows_.clear();
  const int shown = AddTrackRows(tf, &rows_);
  if (!rows_.empty()) tracks_csv_->Append(FormatTracksCsv(rows_));
  frames_csv_->Append(FormatTrackFrameRow(row, shown, tf.warnings));
  if (log_csv_) {
    log_.clear();
    AppendTrackLog(tf, &log_);
    log_csv_->Append(log_);
  }
  ++frames_;
  track_rows_ += shown;
}

bool TrackOutputWriter::writable() const {
  return !tracks_csv_->aborted() && !frames_csv_->aborted() && !(log_csv_ && log_csv_->aborted());
}

void TrackOutputWriter::Commit(const EventsFile& events) {
  AtomicFileWriter events_json(dir_ + "/events.json");
  events_json.Append(FormatEventsJson(events));
  CommitAll({tracks_csv_.get(), &events_json, frames_csv_.get(), log_csv_.get()});
}

void WriteTrackOutputs(const std::string& dir, const std::vector<FrameRow>& frames,
                       const TrackRecorder& rec) {
  WriteFileAtomic(dir + "/tracks.csv", FormatTracksCsv(rec.rows));
  WriteFileAtomic(dir + "/events.json", FormatEventsJson(rec.events));
  WriteFileAtomic(dir + "/frames.csv", FormatTrackFramesCsv(frames, rec));
  if (rec.keep_log)
    WriteFileAtomic(dir + "/track_log.csv", rec.log_csv.empty() ? kTrackLogHeader : rec.log_csv);
}

namespace {

// Sequential reader on VideoSource::Next: luma plane straight from the decoder (no BGR, no
// conversion), decode-ahead on a second core per video.decode_threads, buffers recycled.
class SequentialReader {
 public:
  SequentialReader(const std::string& path, const VideoParams& vp)
      : source_(path, ToSourceOptions(vp)) {}
  bool Read(int, DecodedFrame* f) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!source_.Next(&frame_)) return false;
    f->gray = frame_.gray;  // shared, never overwritten while held
    f->time_s = frame_.time_s;
    f->decode_error = frame_.corrupt;  // flagged; processing restarts after it
    f->decode_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return true;
  }
  const VideoInfo& info() const { return source_.info(); }
  long long frames() const { return source_.info().frame_count; }

 private:
  VideoSource source_;
  Frame frame_;
};

}  // namespace

void RunTrackOnVideo(const std::string& video, const Params& params, TrackRun* run,
                     const std::function<void(long long, long long)>& progress,
                     const TrackedFrameObserver& on_tracked) {
  SequentialReader reader(video, params.video);
  run->frame_count = reader.frames();
  run->recorder.events.video = video;
  run->truncated = reader.info().truncated;
  run->declared_frames = reader.info().declared_frames;
  run->fps_assumed = reader.info().fps_assumed;
  run->frame_size_px = {reader.info().width_px, reader.info().height_px};
  run->notes = SourceNotes(reader.info());
  RunTrackOnFrames([&](int index, DecodedFrame* f) { return reader.Read(index, f); },
                   reader.info().fps, reader.frames(), params, run, progress, on_tracked);
}

void RunTrackOnFrames(const FrameSource& source, double fps, long long total, const Params& params,
                      TrackRun* run, const std::function<void(long long, long long)>& progress,
                      const TrackedFrameObserver& on_tracked) {
  run->recorder.events.fps = fps;
  SequenceRunner::Options options;
  options.track = true;
  options.first_frame = static_cast<int>(run->batch.frames_done);
  options.stop = run->stop;
  options.tbd_maps = run->tbd_maps;
  SequenceRunner runner(params, std::move(options));
  const bool ended = runner.Run(source, [&](const FrameResultPtr& r, const FrameRow& row) {
    const TrackFrame& tf = *r->tracks;
    if (run->on_row) {
      ++run->batch.frames_done;
      run->on_row(row, tf);
      AddWarningEvents(tf, &run->recorder.events);
    } else {
      run->batch.Add(row, *r);
      run->recorder.Add(tf);
    }
    if (on_tracked) on_tracked(r, tf);
    run->recorder.events.frames = r->frame_index + 1;
    if (progress) progress(r->frame_index + 1, total);
  });
  run->stopped = !ended;
}

void ReadDetectRun(const std::string& dir, std::vector<FrameRow>* frames,
                   std::vector<DetectionRow>* detections, std::vector<DetectionRow>* weak,
                   cv::Size* frame_size_px) {
  const std::string fpath = dir + "/frames.csv";
  *frames = ReadFramesCsv(fpath);
  *detections = ReadDetectionsCsv(dir + "/detections.csv");
  if (weak) {
    const std::string wpath = dir + "/" + kWeakDetectionsCsv;
    *weak = std::filesystem::exists(wpath) ? ReadDetectionsCsv(wpath) : std::vector<DetectionRow>{};
  }
  const CsvTable t = ParseCsvTable(ReadFileText(fpath), fpath);
  const int ct = t.Column("time_s");
  if (ct < 0) throw Error(ExitCode::kInputError, fpath + ": no time_s column");
  for (size_t i = 0; i < frames->size() && i < t.rows.size(); ++i)
    (*frames)[i].time_s = t.rows[i][static_cast<size_t>(ct)];
  if (frame_size_px) {
    const std::string rpath = dir + "/run.json";
    *frame_size_px = std::filesystem::exists(rpath) ? ReadRunJsonFrameSize(rpath) : cv::Size();
  }
}

bool ReadTbdCandidates(const std::string& dir, std::vector<DetectionRow>* tbd) {
  const std::string path = dir + "/" + kTbdDetectionsCsv;
  tbd->clear();
  if (!std::filesystem::exists(path)) return false;
  *tbd = ReadDetectionsCsv(path);
  return true;
}

FrameResultPtr WithTracks(const FrameResultPtr& r, TrackFrame tracks) {
  auto copy = std::make_shared<FrameResult>(*r);
  copy->tracks = std::make_shared<const TrackFrame>(std::move(tracks));
  return copy;
}

void RunTrackOnDetections(const std::vector<FrameRow>& frames,
                          const std::vector<DetectionRow>& detections, const Params& params,
                          TrackRecorder* rec, const std::vector<DetectionRow>* weak,
                          cv::Size frame_size_px, const std::vector<DetectionRow>* tbd) {
  Tracker tracker(params);
  static const std::vector<DetectionRow> kNone;
  const std::vector<DetectionRow>& weak_rows = weak ? *weak : kNone;
  const std::vector<DetectionRow>& tbd_rows = tbd ? *tbd : kNone;
  size_t di = 0, wi = 0, ti = 0;
  std::vector<Detection> dets, weak_dets, tbd_dets;
  // The rows of frame `index` from rows[*i] on (rows in frame order) into *out.
  const auto take = [](const std::vector<DetectionRow>& rows, int index, size_t* i,
                       std::vector<Detection>* out) {
    out->clear();
    while (*i < rows.size() && rows[*i].frame_index < index) ++*i;
    while (*i < rows.size() && rows[*i].frame_index == index) out->push_back(rows[(*i)++].det);
  };
  for (const FrameRow& f : frames) {
    take(detections, f.frame_index, &di, &dets);
    take(weak_rows, f.frame_index, &wi, &weak_dets);
    take(tbd_rows, f.frame_index, &ti, &tbd_dets);
    TrackerInput in;
    in.frame_index = f.frame_index;
    in.time_s = f.time_s;
    in.detections = &dets;
    in.weak_detections = &weak_dets;
    if (tbd && params.tbd.enabled) in.tbd_detections = &tbd_dets;
    in.curr_from_prev = f.curr_from_prev;
    in.homography_ok = f.homography_ok;
    in.frame_size_px = frame_size_px;
    rec->Add(tracker.Step(in));
    rec->events.frames = f.frame_index + 1;
  }
  if (frames.size() > 1 && rec->events.fps <= 0) {
    const double span = frames.back().time_s - frames.front().time_s;
    if (span > 0) rec->events.fps = static_cast<double>(frames.size() - 1) / span;
  }
}

}  // namespace aw
