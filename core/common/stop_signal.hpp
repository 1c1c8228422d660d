// SIGINT and SIGTERM for runs that can stop early (`track`, `detect`): inside a StoppableRun the
// first signal only asks the run to stop at its next frame (StopRequested(); the run then writes
// what it computed); outside one, or at a second signal, the process removes its live temporary
// files (core/common/live_temporaries.hpp) and dies of the signal as it would by default.
#pragma once

#include <atomic>
#include <string>

namespace aw {

// Installs the handlers (once, at start-up); a signal ignored by the parent stays ignored.
void InstallStopHandlers();

// Set by the first SIGINT/SIGTERM inside a StoppableRun; read by the sequence runner.
const std::atomic<bool>& StopRequested();
// The signal that set it ("SIGINT", "SIGTERM"; "" when none).
std::string StopSignalName();

// While one lives, the first signal stops the run instead of the process.
class StoppableRun {
 public:
  StoppableRun();
  ~StoppableRun();
  StoppableRun(const StoppableRun&) = delete;
  StoppableRun& operator=(const StoppableRun&) = delete;
};

}  // namespace aw
