#include "core/common/stop_signal.hpp"

#include <signal.h>

#include "core/common/live_temporaries.hpp"

namespace aw {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_stoppable{0};

void OnSignal(int sig) {
  if (g_stoppable.load() > 0 && !g_stop.load()) {
    g_signal.store(sig);
    g_stop.store(true);
    return;
  }
  RemoveLiveTemporaries();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

void InstallStopHandlers() {
  struct sigaction sa = {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM}) {
    struct sigaction old = {};
    // A signal the parent set to be ignored (nohup, a background job) stays ignored.
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    ::sigaction(sig, &sa, nullptr);
  }
}

const std::atomic<bool>& StopRequested() {
  return g_stop;
}

std::string StopSignalName() {
  switch (g_signal.load()) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "";
  }
}

StoppableRun::StoppableRun() {
  g_stoppable.fetch_add(1);
}
StoppableRun::~StoppableRun() {
  g_stoppable.fetch_sub(1);
}

}  // namespace aw
