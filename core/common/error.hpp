// Errors that reach the user: one line naming the problem, and the process exit code it maps to.
#pragma once

#include <stdexcept>
#include <string>

namespace aw {

// Process exit codes, documented in README.md ("Exit codes"). Stable: scripts depend on them.
enum class ExitCode : int {
  kOk = 0,
  kFailure = 1,     // an internal error that is not the user's input
  kUsage = 2,       // bad command line (CLI11 parse errors use this too)
  kBadParams = 3,   // a parameter file or --set value was rejected before any work started
  kInputError = 4,  // an input file (video, image folder, ground truth, scenario) is missing or bad
  kOutputError = 5,  // an output file or folder could not be written
  kPartial = 6,      // the input ended early (truncated); results up to that point were written
  kNoDisplay = 7,    // no GL context could be made (no display for the window, no OSMesa context)
};

inline int ToInt(ExitCode c) {
  return static_cast<int>(c);
}

// Thrown by core for anything the user must be told about. what() is a single line.
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

}  // namespace aw
