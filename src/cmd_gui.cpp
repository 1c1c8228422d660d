// `aerowatch gui [VIDEO]`: the interactive analysis tool. The window lives in a second
// executable, aerowatch-gui, beside this one: it links GLFW and libGL, while this binary links
// libOSMesa for headless rendering, and the two GL libraries must never share a process. This
// command checks the arguments and the display, then execs aerowatch-gui with the same options.
//
// `aerowatch gui VIDEO --bench-latency N` instead runs the tool's real App and views headless
// (OSMesa, in this process: no display, no window) and measures the slider-to-redraw latency
// (ui/latency_bench.hpp): N detection-threshold changes on one frame, median and p95.
//
// `aerowatch gui VIDEO --script FILE` runs the same App headless through a file of the commands
// its panels emit (ui/script.hpp): set, seek, wait, export, screenshot, quit. The whole file is
// checked first; a bad line is a one-line error naming it (exit 2) before anything runs.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "src/command.hpp"
#include "src/gui_options.hpp"
#include "ui/app.hpp"
#include "ui/latency_bench.hpp"
#include "ui/osmesa_target.hpp"
#include "ui/script.hpp"

namespace {

struct BenchOptions {
  int changes = 0;  // > 0: run the latency bench headless instead of the window
  int frame = 0;    // 1-based frame to stand on (0 = a third into the clip)
  double interval_s = 0.3;
  std::string json;    // also write the numbers here
  int whole_clip = 0;  // > 0: the change-to-whole-clip bench, this many changes per key and mode
};

int RunBench(const aw::cli::GuiOptions& o, const BenchOptions& b) {
  if (o.video.empty()) throw aw::Error(aw::ExitCode::kUsage, "--bench-latency needs a VIDEO");
  const aw::Params params = aw::cli::ResolveParams(o.params);
  aw::ui::OsmesaTarget target(cv::Size(o.width, o.height));
  aw::ui::App app(&target);
  app.state().params = params;
  if (!app.Open(o.video)) throw aw::Error(aw::ExitCode::kInputError, app.state().status);
  aw::ui::LatencyBenchOptions lo;
  lo.changes = b.changes;
  lo.frame = b.frame > 0 ? b.frame - 1 : -1;
  lo.interval_s = b.interval_s;
  const aw::ui::LatencyBenchResult r = aw::ui::RunLatencyBench(&app, lo);
  std::fputs(aw::ui::FormatLatencyBench(r).c_str(), stdout);
  if (!b.json.empty()) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"key\": \"%s\", \"frame\": %d, \"video\": [%d, %d], \"window\": [%d, %d], "
                  "\"changes\": %zu, \"median_ms\": %.2f, \"p95_ms\": %.2f, \"max_ms\": %.2f, "
                  "\"ui_frame_ms\": %.2f, \"load_before\": %.2f, \"load_after\": %.2f}\n",
                  r.key.c_str(), r.frame + 1, r.width_px, r.height_px, r.window_w, r.window_h,
                  r.ms.size(), r.median_ms, r.p95_ms, r.max_ms, r.ui_frame_ms, r.load_before,
                  r.load_after);
    aw::WriteFileAtomic(b.json, buf);
  }
  return 0;
}

int RunWholeClipBench(const aw::cli::GuiOptions& o, const BenchOptions& b) {
  if (o.video.empty()) throw aw::Error(aw::ExitCode::kUsage, "--bench-whole-clip needs a VIDEO");
  const aw::Params params = aw::cli::ResolveParams(o.params);
  aw::ui::OsmesaTarget target(cv::Size(o.width, o.height));
  aw::ui::App app(&target);
  app.state().params = params;
  if (!app.Open(o.video)) throw aw::Error(aw::ExitCode::kInputError, app.state().status);
  aw::ui::WholeClipBenchOptions wo;
  wo.changes = b.whole_clip;
  wo.frame = b.frame > 0 ? b.frame - 1 : -1;
  const std::string table = aw::ui::FormatWholeClipBench(aw::ui::RunWholeClipBench(&app, wo));
  std::fputs(table.c_str(), stdout);
  if (!b.json.empty()) aw::WriteFileAtomic(b.json, table);
  return 0;
}

int RunScripted(const aw::cli::GuiOptions& o, const std::string& script_path) {
  if (o.video.empty()) throw aw::Error(aw::ExitCode::kUsage, "--script needs a VIDEO");
  const aw::Params params = aw::cli::ResolveParams(o.params);
  const std::vector<aw::ui::ScriptCommand> script =
      aw::ui::ParseScript(aw::ReadFileText(script_path), script_path, params);
  aw::ui::OsmesaTarget target(cv::Size(o.width, o.height));
  aw::ui::App app(&target);
  app.state().params = params;
  if (!app.Open(o.video)) throw aw::Error(aw::ExitCode::kInputError, app.state().status);
  aw::ui::CheckScript(script, script_path, app.state().frame_count);
  aw::ui::RunScript(script, &app);
  return 0;
}

int RunGui(const aw::cli::GuiOptions& o, const BenchOptions& b, const std::string& script) {
  if ((!script.empty()) + (b.changes > 0) + (b.whole_clip > 0) > 1)
    throw aw::Error(aw::ExitCode::kUsage,
                    "--script, --bench-latency and --bench-whole-clip exclude each other");
  if (!script.empty()) return RunScripted(o, script);
  if (b.whole_clip > 0) return RunWholeClipBench(o, b);
  if (b.changes > 0) return RunBench(o, b);
  (void)aw::cli::ResolveParams(o.params);  // reject bad parameters here, before any window
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0'))
    throw aw::Error(aw::ExitCode::kNoDisplay,
                    "no display for the window (DISPLAY is not set); run under xvfb-run, or use "
                    "`aerowatch report` to render headless");
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw aw::Error(aw::ExitCode::kFailure, "cannot locate /proc/self/exe: " + ec.message());
  const std::string gui = (self.parent_path() / "aerowatch-gui").string();
  if (::access(gui.c_str(), X_OK) != 0)
    throw aw::Error(aw::ExitCode::kFailure,
                    gui + ": the window executable is missing (built with AW_BUILD_GUI=OFF?)");
  std::vector<std::string> args = aw::cli::GuiArgs(o);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(gui.c_str()));
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(gui.c_str(), argv.data());
  throw aw::Error(aw::ExitCode::kFailure, gui + ": exec failed: " + std::strerror(errno));
}

}  // namespace

AW_REGISTER_COMMAND(70, [](CLI::App& app) {
  auto opts = std::make_shared<aw::cli::GuiOptions>();
  auto bench = std::make_shared<BenchOptions>();
  auto script = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("gui", "the interactive analysis tool (window; needs a display)");
  aw::cli::AddGuiOptions(sub, opts.get());
  sub->add_option("--bench-latency", bench->changes,
                  "no window: run the tool headless (OSMesa) and measure the slider-to-redraw "
                  "latency over N threshold changes (median, p95)")
      ->check(CLI::Range(1, 10000));
  sub->add_option("--bench-whole-clip", bench->whole_clip,
                  "no window: measure change-to-whole-clip latency and the redraw in the same "
                  "changes, N changes per key (detect, track, warning), the detect.* replay off "
                  "(before) and on (after) interleaved; prints a table")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--bench-frame", bench->frame,
                  "with --bench-latency: 1-based frame to stand on (default: a third in)")
      ->check(aw::cli::AtLeast(0));
  sub->add_option("--bench-interval", bench->interval_s,
                  "with --bench-latency: seconds between changes (the background pass runs then)")
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--bench-json", bench->json,
                  "with --bench-latency (JSON) or --bench-whole-clip (the table): also write "
                  "the numbers here");
  sub->add_option("--script", *script,
                  "no window: run the tool headless (OSMesa) through this file of commands, one "
                  "a line: set KEY=VALUE, seek FRAME, wait, export DIR, screenshot FILE, quit");
  return aw::cli::Runner{sub, [opts, bench, script] { return RunGui(*opts, *bench, *script); }};
});
