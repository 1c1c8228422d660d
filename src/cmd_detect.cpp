// `aerowatch detect VIDEO --out DIR`: moving-object detection (paper §II) frame by frame;
// writes DIR/frames.csv and DIR/detections.csv (see core/pipeline/detect_io.hpp).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <nlohmann/json.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/pipeline/batch.hpp"
#include "core/pipeline/image_pool.hpp"
#include "src/command.hpp"

namespace {

struct Opts {
  std::string video;
  std::string out;
  aw::cli::ParamsOptions params;
  int dump_frame = 0;  // 1-based; 0 = none
};

// TEMPORARY sequential reader until the `video` branch's VideoSource lands: reads frames in
// order only (no seeking), so it never relies on CAP_PROP_POS_FRAMES.
class SequentialReader {
 public:
  explicit SequentialReader(const std::string& path) : path_(path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
      throw aw::Error(aw::ExitCode::kInputError, path + ": no such file");
    if (std::filesystem::is_directory(path, ec))
      throw aw::Error(aw::ExitCode::kInputError, path + ": is a directory, not a video");
    if (!cap_.open(path, cv::CAP_FFMPEG) || !cap_.isOpened())
      throw aw::Error(aw::ExitCode::kInputError, path + ": cannot open as a video");
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30.0;
    frames_ = static_cast<long long>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
  }
  bool Read(int index, aw::DecodedFrame* f) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!cap_.read(bgr_) || bgr_.empty()) return false;
    size_ = bgr_.size();
    // A pooled buffer: results keep earlier frames, and a free one is reused.
    f->gray = pool_.Acquire(bgr_.size(), CV_8UC1);
    if (bgr_.channels() == 1)
      bgr_.copyTo(f->gray);
    else
      cv::cvtColor(bgr_, f->gray, cv::COLOR_BGR2GRAY);
    f->time_s = index / fps_;
    f->decode_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return true;
  }
  long long frames() const { return frames_; }
  double fps() const { return fps_; }
  cv::Size size() const { return size_; }

 private:
  std::string path_;
  cv::VideoCapture cap_;
  cv::Mat bgr_;
  aw::ImagePool pool_;
  double fps_ = 30;
  cv::Size size_;
  long long frames_ = 0;
};

void WriteOutputs(const std::string& dir, const std::string& video, cv::Size size, double fps,
                  const aw::BatchOutput& out) {
  const nlohmann::json run = {{"video", video},
                              {"width", size.width},
                              {"height", size.height},
                              {"fps", fps},
                              {"frames", out.frames.size()}};
  aw::WriteFileAtomic(dir + "/run.json", run.dump(2) + "\n");
  aw::WriteFileAtomic(dir + "/frames.csv", aw::FormatFramesCsv(out.frames));
  aw::WriteFileAtomic(dir + "/detections.csv", aw::FormatDetectionsCsv(out.detections));
}

int Run(const Opts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  aw::EnsureOutputDir(o.out);
  SequentialReader reader(o.video);
  aw::Pipeline pipeline(params);
  aw::BatchOutput out;
  aw::cli::Progress progress("detect", reader.frames());
  try {
    aw::RunBatch([&](int index, aw::DecodedFrame* f) { return reader.Read(index, f); }, &pipeline,
                 &out,
                 [&](const aw::FrameResultPtr& r) {
                   if (r->frame_index + 1 == o.dump_frame) aw::DumpFrameStages(*r, o.out);
                   progress.Update(r->frame_index + 1);
                 });
  } catch (const aw::Error& e) {
    progress.Finish();
    WriteOutputs(o.out, o.video, reader.size(), reader.fps(), out);
    throw aw::Error(e.code() == aw::ExitCode::kInputError ? aw::ExitCode::kPartial : e.code(),
                    std::string(e.what()) + " (stopped after frame " +
                        std::to_string(out.frames.size()) + "; results so far written)");
  }
  progress.Finish();
  WriteOutputs(o.out, o.video, reader.size(), reader.fps(), out);
  if (out.frames.empty())
    throw aw::Error(aw::ExitCode::kInputError, o.video + ": no decodable frame");
  if (o.dump_frame > static_cast<int>(out.frames.size()))
    throw aw::Error(aw::ExitCode::kUsage, "--dump-frame " + std::to_string(o.dump_frame) +
                                              " is beyond the last frame (" +
                                              std::to_string(out.frames.size()) + ")");
  int ok = 0;
  for (const auto& f : out.frames) ok += f.homography_ok ? 1 : 0;
  std::printf("%zu frames (%d with a homography), %zu detections -> %s\n", out.frames.size(), ok,
              out.detections.size(), o.out.c_str());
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
      ->check(CLI::PositiveNumber);
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
