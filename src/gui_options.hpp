// Options of `aerowatch gui` and of `aerowatch-gui` (which it execs with the same arguments).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "src/command.hpp"

namespace aw::cli {

struct GuiOptions {
  std::string video;
  ParamsOptions params;
  int quit_after_frames = 0;  // > 0: play this many frames, then exit (CI, screenshots)
  std::string screenshot;     // write a PNG of the whole window before exiting
  int width = 1280;           // window size (screen coordinates)
  int height = 800;
};

inline void AddGuiOptions(CLI::App* sub, GuiOptions* o) {
  sub->add_option("VIDEO", o->video,
                  "video to open, or a sweep folder (optional; or drop one on the window)");
  AddParamsOptions(sub, &o->params);
  sub->add_option("--quit-after-frames", o->quit_after_frames,
                  "play N frames of the clip, then exit (with --screenshot: write it first)")
      ->check(AtLeast(0));
  sub->add_option("--screenshot", o->screenshot, "write a PNG of the whole window when quitting");
  sub->add_option("--width", o->width, "window width in pixels")->check(CLI::Range(320, 7680));
  sub->add_option("--height", o->height, "window height in pixels")->check(CLI::Range(240, 4320));
}

// The same options as command-line words (for the exec hand-over).
inline std::vector<std::string> GuiArgs(const GuiOptions& o) {
  std::vector<std::string> a;
  if (!o.video.empty()) a.push_back(o.video);
  if (!o.params.config.empty()) a.insert(a.end(), {"--config", o.params.config});
  if (!o.params.params_file.empty()) a.insert(a.end(), {"--params", o.params.params_file});
  for (const std::string& s : o.params.overrides) a.insert(a.end(), {"--set", s});
  if (o.quit_after_frames > 0)
    a.insert(a.end(), {"--quit-after-frames", std::to_string(o.quit_after_frames)});
  if (!o.screenshot.empty()) a.insert(a.end(), {"--screenshot", o.screenshot});
  a.insert(a.end(), {"--width", std::to_string(o.width), "--height", std::to_string(o.height)});
  return a;
}

}  // namespace aw::cli
