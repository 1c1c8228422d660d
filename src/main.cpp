// aerowatch: detection and tracking of approaching aircraft in onboard video.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "core/common/assets.hpp"
#include "core/common/error.hpp"
#include "core/common/stop_signal.hpp"
#include "src/command.hpp"

namespace {

// Everything a command printed must have reached stdout (a full disk, /dev/full, a closed
// pipe): flushed and checked once at exit. A failure turns a successful run into exit 5 with
// one line on stderr; an earlier error keeps its own code and message.
int CheckStdout(int code) {
  std::cout.flush();
  errno = 0;
  const bool failed = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
  if (!failed || code != 0) return code;
  const int err = errno;
  std::fprintf(stderr, "aerowatch: error: cannot write to standard output (%s)\n",
               err != 0 ? std::strerror(err) : "write failed");
  return aw::ToInt(aw::ExitCode::kOutputError);
}

}  // namespace

int main(int argc, char** argv) {
  aw::InstallStopHandlers();  // SIGINT/SIGTERM: stop `track`/`detect` at the next frame
  CLI::App app{"aerowatch: finds approaching aircraft in onboard video and shows why"};
  app.set_version_flag("--version", std::string("aerowatch ") + AW_VERSION);
  app.require_subcommand(1);
  std::string assets;
  app.add_option("--assets", assets,
                 "folder of the bundled clips, params presets and scenarios (before the command; "
                 "default: $AEROWATCH_ASSETS, else share/aerowatch/assets beside or above the "
                 "executable's folder)");

  auto& registry = aw::cli::Registry();
  std::stable_sort(registry.begin(), registry.end(),
                   [](const auto& a, const auto& b) { return a.order < b.order; });
  std::vector<aw::cli::Runner> runners;
  runners.reserve(registry.size());
  for (const auto& spec : registry) runners.push_back(spec.setup(app));

  const auto is_command = [&](const char* name) {
    for (const auto& r : runners)
      if (r.sub->check_name(name)) return true;
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !is_command(argv[1])) {
    std::fprintf(stderr, "aerowatch: error: unknown command '%s' (see aerowatch --help)\n",
                 argv[1]);
    return aw::ToInt(aw::ExitCode::kUsage);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : aw::ToInt(aw::ExitCode::kUsage);
  }
  for (const auto& r : runners)
    if (r.sub->parsed())
      return CheckStdout(aw::cli::RunReportingErrors([&] {
        if (!assets.empty()) aw::SetAssetsDir(assets);
        return r.run();
      }));
  return aw::ToInt(aw::ExitCode::kUsage);
}
