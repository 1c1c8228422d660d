// `aerowatch gui [VIDEO]`: the interactive analysis tool. The window lives in a second
// executable, aerowatch-gui, beside this one: it links GLFW and libGL, while this binary links
// libOSMesa for headless rendering, and the two GL libraries must never share a process. This
// command checks the arguments and the display, then execs aerowatch-gui with the same options.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/common/error.hpp"
#include "src/command.hpp"
#include "src/gui_options.hpp"

namespace {

int RunGui(const aw::cli::GuiOptions& o) {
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
  auto* sub = app.add_subcommand("gui", "the interactive analysis tool (window; needs a display)");
  aw::cli::AddGuiOptions(sub, opts.get());
  return aw::cli::Runner{sub, [opts] { return RunGui(*opts); }};
});
