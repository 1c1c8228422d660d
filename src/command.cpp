#include "src/command.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/params/params_io.hpp"
#include "core/params/presets.hpp"

namespace aw::cli {

std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

bool RegisterCommand(CommandSpec spec) {
  Registry().push_back(std::move(spec));
  return true;
}

CLI::Validator AtLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || errno != 0 || !std::isfinite(v))
          return "expects a number, got '" + text + "'";
        if (v < static_cast<double>(min))
          return "must be at least " + std::to_string(min) + ", got " + text;
        return {};
      },
      ">= " + std::to_string(min));
}

int RunReportingErrors(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "aerowatch: error: %s\n", e.what());
    return ToInt(e.code());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aerowatch: internal error: %s\n", e.what());
    return ToInt(ExitCode::kFailure);
  }
}

void AddParamsOptions(CLI::App* sub, ParamsOptions* opts, bool with_config) {
  if (with_config)
    sub->add_option("--config", opts->config,
                    "bundled profile over the defaults (paper, beyond, or a preset of "
                    "assets/params)");
  sub->add_option("--params", opts->params_file,
                  "parameter file (JSON) or bundled profile name, over the defaults");
  sub->add_option("--set", opts->overrides,
                  "override one parameter, stage.field=value (repeatable; see `aerowatch params`)")
      ->take_all();
}

std::string ProfilePath(const std::string& name) {
  const std::string path = PresetPath(name);
  if (path.empty()) {
    std::string names;
    for (const std::string& n : PresetNames()) names += (names.empty() ? "" : "|") + n;
    throw Error(ExitCode::kUsage, "unknown profile '" + name + "' (" + names + ")");
  }
  return path;
}

Params ResolveParams(const ParamsOptions& opts) {
  Params params;
  if (!opts.config.empty()) ApplyParamsFile(ProfilePath(opts.config), &params);
  if (!opts.params_file.empty()) {
    // A bare name that is no file is a bundled profile.
    std::error_code ec;
    const bool file = std::filesystem::exists(opts.params_file, ec) ||
                      opts.params_file.find_first_of("/.") != std::string::npos;
    ApplyParamsFile(file ? opts.params_file : ProfilePath(opts.params_file), &params);
  }
  if (!opts.overrides.empty()) ApplyOverrides(opts.overrides, &params);
  return params;
}

Progress::Progress(std::string label, long long total)
    : label_(std::move(label)), total_(total), tty_(::isatty(STDERR_FILENO) != 0) {}

void Progress::Update(long long done) {
  if (total_ <= 0) return;
  const int percent = static_cast<int>(100 * std::min(done, total_) / total_);
  if (tty_) {
    if (percent == last_percent_) return;
    last_percent_ = percent;
    const int width = 30;
    const int filled = percent * width / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%lld/%lld)", label_.c_str(), filled,
                 "##############################", width - filled, "", percent, done, total_);
    std::fflush(stderr);
  } else {
    const int decile = percent / 10;
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %d%% (%lld/%lld)\n", label_.c_str(), decile * 10, done, total_);
  }
}

void Progress::Finish() {
  if (tty_ && last_percent_ >= 0) std::fprintf(stderr, "\n");
}

}  // namespace aw::cli
