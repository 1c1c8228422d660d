// `aerowatch bench [VIDEO...] [--json FILE] [--reps N]`: decode floor, textbook pipeline and the
// real pipeline (detection + tracking, default or given params) timed side by side in one
// process (core/bench/bench_runner.hpp).
//
// With no VIDEO, renders three bundled scenarios once with the synth code and reuses them:
//   640x480   assets/scenarios/approach_with_crossing.json
//   1280x720  assets/scenarios/turning_approach_720p.json
//   1920x1080 the same scenario with its size overridden to 1920x1080
// (decode threads for the decode floor and aerowatch: video.decode_threads, e.g.
// --set video.decode_threads=1), each cut to the first --frames frames (default 150), cached in
// $AW_BENCH_CACHE or else <system temp dir>/aerowatch-bench/<scenario>_<w>x<h>_<frames>f/clip.mp4
// (a clip is reused when its clip.mp4 exists; the synth writer renames it into place only when
// complete).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include <opencv2/core.hpp>

#include "core/bench/bench_runner.hpp"
#include "core/common/assets.hpp"
#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "core/synth/scenario.hpp"
#include "core/synth/synth_clip.hpp"
#include "src/command.hpp"

namespace {

namespace fs = std::filesystem;

struct Opts {
  std::vector<std::string> videos;
  std::string json;
  int reps = 3;
  int frames = 150;
  bool no_textbook = false;
  int opencv_threads = -1;  // -1: OpenCV's default
  aw::cli::ParamsOptions params;
};

std::string CacheDir() {
  if (const char* env = std::getenv("AW_BENCH_CACHE"); env && *env) return env;
  return (fs::temp_directory_path() / "aerowatch-bench").string();
}

std::string EnsureClip(const std::string& scenario_file, int width, int height, int frames) {
  aw::synth::Scenario s = aw::synth::LoadScenario(scenario_file);
  s.width_px = width;
  s.height_px = height;
  const std::string dir = CacheDir() + "/" + s.name + "_" + std::to_string(width) + "x" +
                          std::to_string(height) + "_" + std::to_string(frames) + "f";
  const std::string clip = dir + "/clip.mp4";
  if (fs::exists(clip)) return clip;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw aw::Error(aw::ExitCode::kOutputError, dir + ": cannot create (" + ec.message() + ")");
  std::fprintf(stderr, "bench: rendering %s at %dx%d (%d frames) into %s\n", s.name.c_str(), width,
               height, frames, dir.c_str());
  // Rendered in a child process so the renderer's memory (ground texture pyramids) does not
  // count in the benchmark's peak resident set.
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    int rc = 0;
    try {
      aw::synth::SynthOptions so;
      so.out_dir = dir;
      so.max_frames = frames;
      aw::synth::WriteSyntheticClip(s, so);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      rc = 1;
    }
    std::fflush(nullptr);
    _exit(rc);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0 || !fs::exists(clip))
    throw aw::Error(aw::ExitCode::kFailure, scenario_file + ": rendering the bench clip failed");
  return clip;
}

int Run(const Opts& o) {
  // Before any other work, so every mode runs under the same allocator settings.
  const std::string allocator = aw::ConfigureAllocatorForBench();
  if (o.opencv_threads >= 0) cv::setNumThreads(o.opencv_threads);
  aw::BenchOptions bo;
  bo.params = aw::cli::ResolveParams(o.params);
  bo.reps = o.reps;
  bo.decode_threads = bo.params.video.decode_threads;
  bo.textbook = !o.no_textbook;
  std::vector<std::string> videos = o.videos;
  if (videos.empty()) {
    const std::string scen = aw::AssetsDir() + "/scenarios/";
    videos.push_back(EnsureClip(scen + "approach_with_crossing.json", 640, 480, o.frames));
    videos.push_back(EnsureClip(scen + "turning_approach_720p.json", 1280, 720, o.frames));
    videos.push_back(EnsureClip(scen + "turning_approach_720p.json", 1920, 1080, o.frames));
  }
  std::vector<aw::ClipBench> results;
  for (const std::string& v : videos) {
    std::fprintf(stderr, "bench: %s (%d repetitions)\n", v.c_str(), bo.reps);
    results.push_back(aw::BenchClip(v, bo));
  }
  double load[3] = {0, 0, 0};
  std::vector<double> load_avg;
  if (getloadavg(load, 3) == 3) load_avg.assign(load, load + 3);
  std::printf("%s", aw::FormatBenchTable(results).c_str());
  std::printf("\nallocator: %s\n", allocator.c_str());
  if (load_avg.size() == 3)
    std::printf("load average at the end: %.2f %.2f %.2f\n", load_avg[0], load_avg[1], load_avg[2]);
  if (!o.json.empty())
    aw::WriteFileAtomic(o.json, aw::BenchJson(results, bo, allocator, load_avg).dump(2) + "\n");
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(90, [](CLI::App& app) {
  auto opts = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "bench", "time decode floor, textbook pipeline and aerowatch side by side (fps, stages)");
  sub->add_option("video", opts->videos,
                  "videos to time (default: bundled scenarios rendered at 640x480, 1280x720, "
                  "1920x1080)");
  sub->add_option("--json", opts->json, "also write the results as JSON to this file");
  sub->add_option("--reps", opts->reps, "repetitions per mode; the median is reported")
      ->check(CLI::Range(1, 100));
  sub->add_option("--frames", opts->frames, "frames per rendered default clip")
      ->check(CLI::Range(10, 100000));
  sub->add_flag("--no-textbook", opts->no_textbook, "skip the textbook pipeline");
  sub->add_option("--opencv-threads", opts->opencv_threads,
                  "OpenCV worker threads for every mode (default: OpenCV's choice; 0 or 1 = none)")
      ->check(CLI::Range(0, 64));
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return Run(*opts); }};
});
