// `aerowatch detect VIDEO --out DIR`: moving-object detection (paper §II) frame by frame;
// writes DIR/frames.csv and DIR/detections.csv (see core/pipeline/detect_io.hpp).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/common/live_temporaries.hpp"
#include "core/common/stop_signal.hpp"
#include "core/pipeline/batch.hpp"
#include "core/video/video_source.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video;
  std::string out;
  aw::cli::ParamsOptions params;
  int dump_frame = 0;  // 1-based; 0 = none
};

int Run(const Opts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  // Every input before anything is written: the video, then --dump-frame against its frames.
  aw::VideoSourceOptions vopts;
  vopts.cache_frames = 4;
  aw::VideoSource source(o.video, vopts);
  const aw::VideoInfo& info = source.info();
  if (o.dump_frame > info.frame_count)
    throw aw::Error(aw::ExitCode::kUsage, "--dump-frame " + std::to_string(o.dump_frame) +
                                              " is beyond the last frame (" +
                                              std::to_string(info.frame_count) + ")");
  aw::EnsureOutputDir(o.out);
  aw::RemoveStaleTemporaries(o.out);  // left by runs that were killed
  const cv::Size size(info.width_px, info.height_px);
  aw::Pipeline pipeline(params);
  // The rows go straight into the files' temporary names (nothing per frame is kept); they are
  // renamed into place when the run ends, also when the input breaks (the frames so far). A
  // write error (disk full) leaves no temporary file and the previous files untouched.
  // SIGINT/SIGTERM stops the run at the next frame: the frames so far are written, exit 6.
  const aw::StoppableRun stoppable;
  aw::DetectRunWriter writer(o.out, o.video, size, info.fps, params.tbd.enabled);
  aw::BatchOutput out;
  out.sink = [&](const aw::FrameRow& row, const aw::FrameResult& r) {
    writer.Add(row, r.detection.detections, r.detection.weak_detections, r.tbd.detections);
  };
  aw::cli::Progress progress("detect", info.frame_count);
  aw::Frame frame;
  bool stopped = false;
  try {
    const auto read = [&](int, aw::DecodedFrame* f) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!source.Next(&frame)) return false;
      f->gray = frame.gray;  // shared, never overwritten while held
      f->time_s = frame.time_s;
      f->decode_error = frame.corrupt;  // skipped and flagged; processing restarts after it
      f->decode_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return true;
    };
    stopped = !aw::RunBatch(
        read, &pipeline, &out,
        [&](const aw::FrameResultPtr& r) {
          if (r->frame_index + 1 == o.dump_frame) aw::DumpFrameStages(*r, o.out);
          progress.Update(r->frame_index + 1);
        },
        &aw::StopRequested());
  } catch (const aw::Error& e) {
    progress.Finish();
    if (!writer.writable()) throw;  // a write failed (disk full): nothing is renamed
    writer.Commit();
    throw aw::Error(e.code() == aw::ExitCode::kInputError ? aw::ExitCode::kPartial : e.code(),
                    std::string(e.what()) + " (stopped after frame " +
                        std::to_string(writer.frames()) + "; results so far written)");
  }
  progress.Finish();
  writer.Commit();
  if (stopped)
    throw aw::Error(aw::ExitCode::kPartial,
                    aw::InterruptedMessage(o.video, aw::StopSignalName(), writer.frames()));
  if (writer.frames() == 0)
    throw aw::Error(aw::ExitCode::kInputError, o.video + ": no decodable frame");
  if (o.dump_frame > writer.frames())
    throw aw::Error(aw::ExitCode::kUsage, "--dump-frame " + std::to_string(o.dump_frame) +
                                              " is beyond the last frame (" +
                                              std::to_string(writer.frames()) + ")");
  if (info.fps_assumed)
    std::fprintf(stderr, "aerowatch: note: %s\n", aw::AssumedFpsNote(o.video, info.fps).c_str());
  for (const std::string& note : aw::SourceNotes(info))
    std::fprintf(stderr, "aerowatch: note: %s\n", note.c_str());
  std::printf("%lld frames (%lld with a homography), %lld detections -> %s\n", writer.frames(),
              writer.homography_ok(), writer.detections(), o.out.c_str());
  if (info.truncated)
    throw aw::Error(aw::ExitCode::kPartial,
                    aw::TruncatedMessage(o.video, writer.frames(), info.declared_frames));
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(30, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("detect", "detect moving objects frame by frame (paper §II)");
  sub->add_option("video", opts->video, "input video")->required();
  sub->add_option("--out", opts->out, "output folder (frames.csv, detections.csv)")->required();
  sub->add_option("--dump-frame", opts->dump_frame,
                  "also write PNGs of this frame's stages (1-based)")
      ->check(aw::cli::AtLeast(1));
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
