// aerowatch-gui: the analysis tool's window (GLFW + libGL). Started by `aerowatch gui`, with the
// same options; never links libOSMesa.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.hpp"
#include "core/common/fs_util.hpp"
#include "src/command.hpp"
#include "src/gui_options.hpp"
#include "ui/app.hpp"
#include "ui/glfw_target.hpp"
#include "ui/settings.hpp"

namespace {

// ~/.config/aerowatch (or $XDG_CONFIG_HOME/aerowatch), created on demand; "" when unknown.
std::string ConfigDir() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  std::filesystem::path dir;
  if (xdg != nullptr && *xdg != '\0')
    dir = std::filesystem::path(xdg) / "aerowatch";
  else if (home != nullptr && *home != '\0')
    dir = std::filesystem::path(home) / ".config" / "aerowatch";
  else
    return "";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return ec ? "" : dir.string();
}

void WriteScreenshot(const cv::Mat& rgba, const std::string& path) {
  cv::Mat bgra;
  cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", bgra, png))
    throw aw::Error(aw::ExitCode::kOutputError, path + ": PNG encoding failed");
  aw::WriteFileAtomic(path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

int Run(const aw::cli::GuiOptions& o) {
  const aw::Params params = aw::cli::ResolveParams(o.params);
  const bool scripted = o.quit_after_frames > 0;
  // Scripted runs (CI, screenshots) neither read nor write the user's layout and settings.
  const std::string config = scripted ? "" : ConfigDir();
  aw::ui::GlfwTarget target(cv::Size(o.width, o.height), "aerowatch",
                            config.empty() ? "" : config + "/imgui.ini");
  aw::ui::App app(&target);
  if (!config.empty()) aw::ui::LoadSettingsFile(config + "/settings.json", &app.state());
  app.state().params = params;
  if (!o.video.empty() && !app.Open(o.video))
    throw aw::Error(aw::ExitCode::kInputError, app.state().status);
  if (scripted && app.state().frame_count > 0) app.Apply(aw::ui::cmd::TogglePlay{});

  double last = target.Time();
  while (true) {
    const double now = target.Time();
    const double dt = std::max(1e-4, now - last);
    last = now;
    if (!app.RunFrame(dt)) break;  // (dropped files are opened by RunFrame)
    if (scripted) {
      const bool done = app.frames_displayed() >= o.quit_after_frames ||
                        (app.state().frame_count == 0) ||
                        (!app.state().playing && app.frames_displayed() > 0 &&
                         app.session() != nullptr && !app.session()->Busy());
      if (done) {
        if (!o.screenshot.empty()) {
          WriteScreenshot(target.ReadPixels(), o.screenshot);
          std::printf("wrote %s (%d frames shown)\n", o.screenshot.c_str(), app.frames_displayed());
        }
        break;
      }
    }
    target.Present();
    // Redraw only when something changes: while the worker computes, wake as soon as its result
    // is in (at most a 60 Hz frame later); when settled, sleep until input (the timeline of the
    // background pass still refreshes 10 times a second).
    if (app.Settled())
      target.WaitEvents(0.1);
    else
      app.Pace();
  }
  if (!config.empty()) aw::ui::SaveSettingsFile(config + "/settings.json", app.state());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"aerowatch-gui: the analysis tool's window (start it as `aerowatch gui`)"};
  aw::cli::GuiOptions opts;
  aw::cli::AddGuiOptions(&cli, &opts);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : aw::ToInt(aw::ExitCode::kUsage);
  }
  return aw::cli::RunReportingErrors([&] { return Run(opts); });
}
