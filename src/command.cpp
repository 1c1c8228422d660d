#include "src/command.hpp"

#include <unistd.h>

#include <cstdio>

#include "core/common/error.hpp"
#include "core/params/params_io.hpp"

namespace aw::cli {

std::vector<CommandSpec>& Registry() {
  static std::vector<CommandSpec> registry;
  return registry;
}

bool RegisterCommand(CommandSpec spec) {
  Registry().push_back(std::move(spec));
  return true;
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

void AddParamsOptions(CLI::App* sub, ParamsOptions* opts) {
  sub->add_option("--params", opts->params_file, "parameter file (JSON), over the defaults");
  sub->add_option("--set", opts->overrides,
                  "override one parameter, stage.field=value (repeatable; see `aerowatch params`)")
      ->take_all();
}

Params ResolveParams(const ParamsOptions& opts) {
  Params params = opts.params_file.empty() ? Params{} : LoadParamsFile(opts.params_file);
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
