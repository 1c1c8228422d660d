// `aerowatch track VIDEO --out DIR`: detection and tracking (paper §II-III) with the approach
// warning; writes DIR/tracks.csv, DIR/events.json, DIR/frames.csv (core/run/track_run.hpp).
// With --from-detect DETECT_DIR the detection stage is not rerun: the tracker reads that
// folder's frames.csv (estimated homographies) and detections.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/common/live_temporaries.hpp"
#include "core/common/stop_signal.hpp"
#include "core/run/track_run.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video;
  std::string out;
  std::string from_detect;
  bool log = false;
  aw::cli::ParamsOptions params;
};

void PrintSummary(const aw::EventsFile& events, long long frames, long long track_rows,
                  const std::string& out) {
  std::printf("%lld frames, %lld track rows, %zu warnings -> %s\n", frames, track_rows,
              events.warnings.size(), out.c_str());
  for (const aw::WarningEvent& w : events.warnings) {
    if (std::isfinite(w.ttc_s))
      std::printf("  warning: track %d at frame %d (%.2f s), p=%.2f, ttc %.1f s\n", w.track_id,
                  w.frame, w.time_s, w.probability, w.ttc_s);
    else
      std::printf("  warning: track %d at frame %d (%.2f s), p=%.2f, ttc unknown\n", w.track_id,
                  w.frame, w.time_s, w.probability);
  }
}

int Run(const Opts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  aw::EnsureOutputDir(o.out);
  aw::RemoveStaleTemporaries(o.out);  // left by runs that were killed
  if (!o.from_detect.empty()) {
    std::vector<aw::FrameRow> frames;
    std::vector<aw::DetectionRow> dets, weak;
    cv::Size frame_size_px;
    aw::ReadDetectRun(o.from_detect, &frames, &dets, &weak, &frame_size_px);
    std::vector<aw::DetectionRow> tbd;
    if (params.tbd.enabled && !aw::ReadTbdCandidates(o.from_detect, &tbd))
      throw aw::Error(aw::ExitCode::kInputError,
                      o.from_detect + ": no " + aw::kTbdDetectionsCsv +
                          " (detected with tbd.enabled=false): detect again with the channel on, "
                          "or track with tbd.enabled=false");
    if (frame_size_px.empty() && params.warning.decision == aw::WarningDecision::kCollision)
      throw aw::Error(aw::ExitCode::kInputError,
                      o.from_detect +
                          ": no frame size (run.json): the collision decision needs the camera's "
                          "frame; detect again, or track with warning.decision=paper");
    aw::TrackRecorder rec;
    rec.keep_log = o.log;
    rec.events.video = o.video;
    aw::RunTrackOnDetections(frames, dets, params, &rec, &weak, frame_size_px, &tbd);
    aw::WriteTrackOutputs(o.out, frames, rec);
    PrintSummary(rec.events, static_cast<long long>(frames.size()),
                 static_cast<long long>(rec.rows.size()), o.out);
    return 0;
  }
  // The rows stream into the files' temporary names (nothing per frame is kept) and are renamed
  // into place when the run ends, also when the input breaks (the frames so far). A write error
  // (disk full) leaves no temporary file and the previous files untouched. SIGINT/SIGTERM stops
  // the run at the next frame: the frames so far are written as a complete set, exit 6.
  const aw::StoppableRun stoppable;
  aw::TrackOutputWriter writer(o.out, o.log);
  aw::TrackRun run;
  run.stop = &aw::StopRequested();
  long long undecodable = 0;  // frames kept at their numbers but not decoded (decode_error)
  run.on_row = [&](const aw::FrameRow& row, const aw::TrackFrame& tf) {
    undecodable += row.decode_error ? 1 : 0;
    writer.Add(row, tf);
  };
  std::unique_ptr<aw::cli::Progress> bar;
  try {
    aw::RunTrackOnVideo(o.video, params, &run, [&](long long done, long long total) {
      if (!bar) bar = std::make_unique<aw::cli::Progress>("track", total);
      bar->Update(done);
    });
  } catch (const aw::Error& e) {
    if (bar) bar->Finish();
    if (writer.frames() == 0 || !writer.writable()) throw;  // nothing to keep, or disk full
    writer.Commit(run.recorder.events);
    throw aw::Error(e.code() == aw::ExitCode::kInputError ? aw::ExitCode::kPartial : e.code(),
                    std::string(e.what()) + " (stopped after frame " +
                        std::to_string(writer.frames()) + "; results so far written)");
  }
  if (bar) bar->Finish();
  if (writer.frames() == 0 && !run.stopped)
    throw aw::Error(aw::ExitCode::kInputError, o.video + ": no decodable frame");
  writer.Commit(run.recorder.events);
  if (run.fps_assumed)
    std::fprintf(stderr, "aerowatch: note: %s\n",
                 aw::AssumedFpsNote(o.video, run.recorder.events.fps).c_str());
  for (const std::string& note : run.notes)
    std::fprintf(stderr, "aerowatch: note: %s\n", note.c_str());
  PrintSummary(run.recorder.events, writer.frames(), writer.track_rows(), o.out);
  if (undecodable > 0)
    std::printf(
        "  %lld frames could not be decoded: kept at their numbers, decode_error in "
        "frames.csv\n",
        undecodable);
  if (run.stopped)
    throw aw::Error(aw::ExitCode::kPartial,
                    aw::InterruptedMessage(o.video, aw::StopSignalName(), writer.frames()));
  if (run.truncated)
    throw aw::Error(aw::ExitCode::kPartial,
                    aw::TruncatedMessage(o.video, writer.frames(), run.declared_frames));
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(40, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub =
      app.add_subcommand("track", "detect, track and warn of approaching aircraft (paper §II-III)");
  sub->add_option("video", opts->video, "input video")->required();
  sub->add_option("--out", opts->out, "output folder (tracks.csv, events.json, frames.csv)")
      ->required();
  sub->add_option("--from-detect", opts->from_detect,
                  "reuse this `aerowatch detect` output folder instead of running detection");
  sub->add_flag("--log", opts->log,
                "also write DIR/track_log.csv: every track report of every frame (state, box, "
                "probability, the warning decision's estimate and verdict, the channel that fed "
                "it)");
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
