// `aerowatch report VIDEO --out DIR [--params F] [--set k=v] [--gt GT_DIR] [--video]
// [--every N] [--key-tracks N] [--compare OTHER]`: the pipeline and tracker over a clip, drawn
// headless (OSMesa) with the analysis tool's own views into DIR/index.html (images inlined,
// overlay.mp4 beside it), DIR/summary.json, the images, and tracks.csv / events.json / frames.csv
// as `track` writes them (ui/report.hpp). Exit codes as `track`: 6 when the clip is truncated (the
// report of the frames so far is written and says so). `aerowatch report-suite --out DIR`: the same
// for every bundled scenario plus an index page.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "core/common/error.hpp"
#include "src/command.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/report.hpp"

namespace {

// Makes one offscreen context in a child process first: some Mesa builds crash inside
// OSMesaCreateContextExt instead of failing (e.g. GALLIUM_DRIVER naming a driver they lack).
// A crash there becomes one error line and exit code 7 here, not a crash of the report.
void ProbeOsmesaOnce() {
  static bool probed = false;
  if (probed) return;
  probed = true;
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return;  // cannot probe: try in-process
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (null_fd >= 0) {
      ::dup2(null_fd, STDOUT_FILENO);
      ::dup2(null_fd, STDERR_FILENO);
    }
    try {
      aw::ui::OsmesaTarget probe(cv::Size(16, 16));
    } catch (...) {
      ::_exit(7);
    }
    ::_exit(0);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 7))
    return;  // works, or fails cleanly (the in-process attempt then names the reason)
  const char* driver = std::getenv("GALLIUM_DRIVER");
  throw aw::Error(aw::ExitCode::kNoDisplay,
                  std::string("OSMesa: making an offscreen GL context crashed") +
                      (WIFSIGNALED(status) ? " (signal " + std::to_string(WTERMSIG(status)) + ")"
                                           : std::string()) +
                      (driver != nullptr ? std::string("; GALLIUM_DRIVER=") + driver +
                                               " (unset it or use llvmpipe)"
                                         : std::string()));
}

std::unique_ptr<aw::ui::RenderTarget> MakeOsmesa(cv::Size size) {
  ProbeOsmesaOnce();
  return std::make_unique<aw::ui::OsmesaTarget>(size);  // aw::Error(kNoDisplay) when it cannot
}

std::string ParamsSource(const aw::cli::ParamsOptions& p) {
  std::string s = p.params_file.empty() ? "defaults" : p.params_file;
  if (!p.config.empty()) s = "--config " + p.config + (p.params_file.empty() ? "" : " " + s);
  for (const std::string& o : p.overrides) s += " --set " + o;
  return s;
}

// The pass's progress bar, made on the first update (the total is known then).
struct Bar {
  std::string label;
  std::unique_ptr<aw::cli::Progress> bar;
  void Update(long long done, long long total) {
    if (!bar) bar = std::make_unique<aw::cli::Progress>(label, total);
    bar->Update(done);
  }
  void Finish() {
    if (bar) bar->Finish();
    bar.reset();
  }
};

struct ReportOpts {
  std::string video;
  std::string out;
  std::string gt;
  bool video_out = false;
  int every = 0;
  int key_tracks = 24;
  std::string compare;
  aw::cli::ParamsOptions params;
};

int RunReport(const ReportOpts& o) {
  aw::ui::ReportOptions ro;
  ro.params = aw::cli::ResolveParams(o.params);
  ro.params_source = ParamsSource(o.params);
  ro.video = o.video;
  ro.out_dir = o.out;
  ro.gt_dir = o.gt;
  ro.write_video = o.video_out;
  ro.every = o.every;
  ro.max_warned_key_tracks = o.key_tracks;
  ro.compare = o.compare;
  Bar bar{"report", nullptr};
  aw::ui::ReportOutcome out;
  try {
    out = aw::ui::WriteReport(ro, MakeOsmesa,
                              [&](long long done, long long total) { bar.Update(done, total); });
  } catch (...) {
    bar.Finish();
    throw;
  }
  bar.Finish();
  for (const std::string& note : out.notes)
    std::fprintf(stderr, "aerowatch: note: %s\n", note.c_str());
  std::printf("%d frames, %d tracks shown, %d warning%s, %.1f s -> %s\n", out.frames, out.tracks,
              out.warnings, out.warnings == 1 ? "" : "s", out.total_s, out.index_html.c_str());
  return 0;
}

struct SuiteOpts {
  std::string out = "report-suite";
  std::vector<std::string> only;
  std::string compare;
  aw::cli::ParamsOptions params;
};

int RunSuite(const SuiteOpts& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  Bar bar{"", nullptr};
  std::vector<aw::ui::SuiteEntry> entries;
  try {
    entries = aw::ui::WriteReportSuite(
        o.out, params, ParamsSource(o.params), o.only, MakeOsmesa,
        [&](const std::string& name) {
          bar.Finish();
          bar.label = "report " + name;
        },
        [&](long long done, long long total) { bar.Update(done, total); }, o.compare);
  } catch (...) {
    bar.Finish();
    throw;
  }
  bar.Finish();
  for (const aw::ui::SuiteEntry& e : entries)
    std::printf("%-30s warned %-5s false %d  -> %s/%s\n", e.name.c_str(),
                e.score.WarnedText().c_str(), e.score.false_warnings, o.out.c_str(),
                e.report.c_str());
  std::printf("%zu reports -> %s/index.html\n", entries.size(), o.out.c_str());
  return 0;
}

}  // namespace

AW_REGISTER_COMMAND(45, [](CLI::App& app) {
  auto opts = std::make_shared<ReportOpts>();
  auto* sub = app.add_subcommand(
      "report", "headless report of a clip: index.html, summary.json, PNGs (OSMesa, no display)");
  sub->add_option("video", opts->video, "input video")->required();
  sub->add_option("--out", opts->out, "output folder")->required();
  sub->add_option("--gt", opts->gt, "ground-truth folder (gt.csv, gt_objects.json): adds eval");
  sub->add_flag("--video", opts->video_out, "also write overlay.mp4 with the rectangles burned in");
  sub->add_option("--every", opts->every, "contact sheet: every Nth frame (default: ~24 cells)")
      ->check(aw::cli::AtLeast(1));
  sub->add_option("--key-tracks", opts->key_tracks,
                  "warned tracks whose key frames and filmstrip are drawn, the first to end "
                  "(default 24; the others are in the tables)")
      ->check(aw::cli::AtLeast(0));
  sub->add_option("--compare", opts->compare,
                  "run against run: a parameter file (the clip is tracked again with it) or an "
                  "earlier report folder of the same clip");
  sub->footer(
      "The folder is written fresh: files of the report's own names left by an earlier run are "
      "removed; other files are kept.");
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return RunReport(*opts); }};
});

AW_REGISTER_COMMAND(56, [](CLI::App& app) {
  auto opts = std::make_shared<SuiteOpts>();
  auto* sub = app.add_subcommand(
      "report-suite", "reports of every bundled scenario plus an index page comparing them");
  sub->add_option("--out", opts->out,
                  "output folder (scenes/, one report per scenario, index.html)");
  sub->add_option("--scenario", opts->only, "only these scenario names")->take_all();
  sub->add_option("--compare", opts->compare,
                  "a parameter file: every scenario tracked again with it, both runs side by side");
  aw::cli::AddParamsOptions(sub, &opts->params);
  return aw::cli::Runner{sub, [opts] { return RunSuite(*opts); }};
});
