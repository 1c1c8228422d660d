// Subcommand registry of the `aerowatch` executable. Each src/cmd_*.cpp registers itself:
//
//   AW_REGISTER_COMMAND(20, [](CLI::App& app) {
//     auto opts = std::make_shared<Opts>();
//     auto* sub = app.add_subcommand("detect", "...");
//     sub->add_option(...);
//     return Runner{sub, [opts] { return RunDetect(*opts); }};
//   });
//
// Runners return a process exit code (aw::ExitCode) or throw aw::Error; main() turns the
// error into one line on stderr and its exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/params/params.hpp"

namespace aw::cli {

struct Runner {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

struct CommandSpec {
  int order;  // position in `aerowatch --help`
  std::function<Runner(CLI::App&)> setup;
};

std::vector<CommandSpec>& Registry();
bool RegisterCommand(CommandSpec spec);

// Runs `body` and returns its exit code. An aw::Error becomes one line on stderr
// ("aerowatch: error: ...") and its ExitCode; any other exception an internal error (kFailure).
int RunReportingErrors(const std::function<int()>& body);

// A count option's lower bound, with a one-line message naming it ("must be at least 1, got 0");
// CLI11's PositiveNumber and NonNegativeNumber name a range up to DBL_MAX instead.
CLI::Validator AtLeast(long long min);

// --config NAME (a bundled profile, assets/params/NAME.json), --params FILE (a parameter file,
// or the name of a bundled profile) and --set stage.field=value (repeatable) on a subcommand.
struct ParamsOptions {
  std::string config;
  std::string params_file;
  std::vector<std::string> overrides;
};
// with_config = false leaves --config to the subcommand (eval-suite's list of configurations).
void AddParamsOptions(CLI::App* sub, ParamsOptions* opts, bool with_config = true);
// Defaults, then the profile, then the file, then the overrides; throws aw::Error(kUsage) for an
// unknown profile and aw::Error(kBadParams) for bad parameters, before any work.
Params ResolveParams(const ParamsOptions& opts);

// Progress on stderr: a one-line bar on a TTY, otherwise a line every 10%.
class Progress {
 public:
  Progress(std::string label, long long total);
  void Update(long long done);
  void Finish();

 private:
  std::string label_;
  long long total_;
  bool tty_;
  int last_decile_ = -1;
  int last_percent_ = -1;
};

}  // namespace aw::cli

#define AW_CONCAT_INNER(a, b) a##b
#define AW_CONCAT(a, b) AW_CONCAT_INNER(a, b)
#define AW_REGISTER_COMMAND(order, ...)                   \
  static const bool AW_CONCAT(aw_registered_, __LINE__) = \
      ::aw::cli::RegisterCommand(::aw::cli::CommandSpec{order, __VA_ARGS__})
