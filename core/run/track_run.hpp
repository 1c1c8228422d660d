// Running the tracker over a clip and writing what `aerowatch track` writes:
//   DIR/tracks.csv  MOTChallenge rows frame,id,x,y,w,h,conf,-1,-1,-1 (1-based frames; box =
//                   Kalman estimate; conf = approach probability) for confirmed and coasting
//                   tracks;
//   DIR/events.json one entry per track at its first warning (core/eval/track_eval.hpp);
//   DIR/frames.csv  the `detect` columns plus tracks (confirmed + coasting) and warnings.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/eval/track_eval.hpp"
#include "core/io/mot_io.hpp"
#include "core/pipeline/batch.hpp"
#include "core/track/tracker.hpp"

namespace aw {

// Columns of TrackRecorder::log_csv (frame 1-based, boxes in that frame's pixels, NaN empty;
// detected_weak: 1 when the frame's hit is a weak candidate (TrackReport::detection_weak; then
// detected is 1 too); warning_blocked_by: TrackReport::warning_blocked_by, the failing tests of
// the decision; ttc_s .. p_warn: the collision estimate, TrackReport's fields of those names;
// channel: what fed the track this frame, TrackLogChannel).
inline constexpr const char* kTrackLogHeader =
    "frame,id,state,detected,x,y,w,h,probability,log_likelihood,warning,show_hit_ratio,"
    "detected_weak,warning_blocked_by,ttc_s,ttc_sigma_s,miss_sizes,miss_sigma_sizes,p_collision,"
    "p_warn,channel\n";

// The detection channel that fed a track this frame: "difference" (a frame-difference
// detection), "weak" (a weak candidate of the frame difference), "tbd" (a track-before-detect
// candidate), "" (not detected).
const char* TrackLogChannel(const TrackReport& t);

// One frame's share of the files, from the tracker's output: its tracks.csv rows (confirmed and
// coasting tracks; returns how many), its warning events, its track_log.csv lines.
int AddTrackRows(const TrackFrame& f, std::vector<MotRow>* rows);
void AddWarningEvents(const TrackFrame& f, EventsFile* events);
void AppendTrackLog(const TrackFrame& f, std::string* log_csv);
// The frames.csv line `track` writes: the detect columns, then tracks and warnings (newline).
std::string FormatTrackFrameRow(const FrameRow& row, int tracks, int warnings);

// Collects the file rows from each frame's tracker output, in memory (the GUI's export, tracking
// from a detect folder). RunTrackOnVideo streams them instead (TrackRun::on_row).
struct TrackRecorder {
  std::vector<MotRow> rows;
  EventsFile events;
  std::vector<int> tracks_per_frame;    // per recorded frame
  std::vector<int> warnings_per_frame;  // per recorded frame
  // When keep_log: one CSV row per track report (every state), header kTrackLogHeader.
  bool keep_log = false;
  std::string log_csv;
  void Add(const TrackFrame& f);
};

// The detect frames.csv text with two columns appended (tracks, warnings; 0 past the end).
std::string FormatTrackFramesCsv(const std::vector<FrameRow>& frames, const TrackRecorder& rec);

// Writes the three files atomically into dir (which must exist).
void WriteTrackOutputs(const std::string& dir, const std::vector<FrameRow>& frames,
                       const TrackRecorder& rec);

class AtomicFileWriter;

// Streams what `aerowatch track` writes into DIR, frame by frame: tracks.csv, frames.csv (and
// track_log.csv with `log`) grow under temporary names (AtomicFileWriter); Commit() writes
// events.json and renames every file into place (none when any fails to flush). Destroyed
// without Commit(), it leaves no temporary file and the previous files untouched. Holds nothing
// per frame. The bytes are those WriteTrackOutputs writes for the same frames.
class TrackOutputWriter {
 public:
  TrackOutputWriter(const std::string& dir, bool log);
  ~TrackOutputWriter();
  // Frame `row` (the detect columns) and the tracker's output for that frame, in frame order.
  void Add(const FrameRow& row, const TrackFrame& tf);
  void Commit(const EventsFile& events);
  bool writable() const;  // false once a file failed to write
  long long frames() const { return frames_; }
  long long track_rows() const { return track_rows_; }

 private:
  std::string dir_;
  std::unique_ptr<AtomicFileWriter> tracks_csv_, frames_csv_, log_csv_;
  std::vector<MotRow> rows_;  // this frame's (reused)
  std::string log_;           // this frame's (reused)
  long long frames_ = 0, track_rows_ = 0;
};

struct TrackRun {
  // Without on_row: every frame's rows are kept (batch.frames/detections, recorder). With it,
  // each frame's row and tracker output go to on_row (frame order, calling thread) and nothing
  // per frame is kept: recorder holds only the warning events (recorder.events), batch only the
  // frame count (batch.frames_done).
  std::function<void(const FrameRow& row, const TrackFrame& tf)> on_row;
  BatchOutput batch;
  TrackRecorder recorder;
  long long frame_count = 0;  // from the container (0 = unknown)
  // Set by RunTrackOnVideo from the source (VideoInfo): the file ends before the container
  // said it would (frames after the cut are not in the index), and what it declared (0 =
  // unknown); the frame rate is not in the file (recorder.events.fps is then the assumed one).
  bool truncated = false;
  long long declared_frames = 0;
  bool fps_assumed = false;
  cv::Size frame_size_px;          // set by RunTrackOnVideo from the source (empty = unknown)
  std::vector<std::string> notes;  // set by RunTrackOnVideo: SourceNotes of the source
  // Read before each frame (may be null): once set, the run ends after the frame being
  // delivered and `stopped` is true; the frames delivered so far are the run's output.
  const std::atomic<bool>* stop = nullptr;
  bool stopped = false;
  // Each frame's result carries the track-before-detect channel's grids when it runs
  // (Pipeline::SetKeepTbdMaps), for an observer that draws them (the report).
  bool tbd_maps = false;
};

// Sees each frame's pipeline result and the tracker's output for it, in frame order, on the
// calling thread (e.g. the report keeps the few frames it will draw).
using TrackedFrameObserver = std::function<void(const FrameResultPtr& r, const TrackFrame& t)>;

// Detection (the frame-local pipeline) and tracking of its detections over a video, in frame
// order (the sequence runner, core/pipeline/sequence_runner.hpp). On an error (aw::Error) the
// frames processed so far stay in *run; the error is rethrown.
void RunTrackOnVideo(const std::string& video, const Params& params, TrackRun* run,
                     const std::function<void(long long done, long long total)>& progress = {},
                     const TrackedFrameObserver& on_tracked = {});

// The same over frames from any source (frame order; `fps` goes into events.json, `total` is
// the expected frame count for `progress`, 0 = unknown).
void RunTrackOnFrames(const FrameSource& source, double fps, long long total, const Params& params,
                      TrackRun* run,
                      const std::function<void(long long done, long long total)>& progress = {},
                      const TrackedFrameObserver& on_tracked = {});

// Reads an `aerowatch detect` output folder (frames.csv with time_s and homographies,
// detections.csv) and, when `weak` is given, weak_detections.csv (detect.weak_seed_ratio; empty
// when the folder has none); when `frame_size_px` is given, the frame size from run.json (empty
// when the folder has no run.json or it names no size).
void ReadDetectRun(const std::string& dir, std::vector<FrameRow>* frames,
                   std::vector<DetectionRow>* detections, std::vector<DetectionRow>* weak = nullptr,
                   cv::Size* frame_size_px = nullptr);

// A copy of r whose `tracks` slot holds this frame's tracker output (images stay shared).
FrameResultPtr WithTracks(const FrameResultPtr& r, TrackFrame tracks);

// The track-before-detect candidates of a detect folder (tbd_detections.csv) into *tbd; false
// (and *tbd empty) when the folder has none because the channel did not run.
bool ReadTbdCandidates(const std::string& dir, std::vector<DetectionRow>* tbd);

// Tracking alone over the outputs of `aerowatch detect` (frames.csv with the estimated
// homographies, detections.csv). `weak` (may be null): the weak candidates
// (TrackerInput::weak_detections) by frame. frame_size_px: TrackerInput::frame_size_px of
// every frame (empty = unknown). `tbd` (may be null): the track-before-detect candidates
// (TrackerInput::tbd_detections) by frame, as a run on the video with tbd.enabled gives them;
// taken only with params.tbd.enabled, as the live pipeline runs the channel only then.
void RunTrackOnDetections(const std::vector<FrameRow>& frames,
                          const std::vector<DetectionRow>& detections, const Params& params,
                          TrackRecorder* rec, const std::vector<DetectionRow>* weak = nullptr,
                          cv::Size frame_size_px = {},
                          const std::vector<DetectionRow>* tbd = nullptr);

}  // namespace aw
