#include "stop_signals.hpp"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

namespace forestinv::app {
namespace {

// The watcher holds this while it stops a run, so the run's control cannot be
// unregistered (and destroyed) under it.
std::mutex g_mutex;
pipeline::RunControl* g_active = nullptr;

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

// A dedicated thread takes the signals with sigwait(), so what it does need
// not be async-signal-safe: it can wait for a commit and write the manifest.
[[noreturn]] void Watch() {
  const sigset_t set = StopSignals();
  int signal_number = 0;
  while (sigwait(&set, &signal_number) != 0) {
  }
  const std::string name = signal_number == SIGINT ? "SIGINT" : "SIGTERM";
  std::string where;
  {
    const std::lock_guard<std::mutex> lock(g_mutex);
    if (g_active != nullptr) where = " " + g_active->Stop("stopped by " + name);
  }
  const std::string message =
      "forestinv: stopped by " + name + where +
      (where.empty() ? "" : "; finished stages are kept, run the same command again to resume") + "\n";
  std::cerr << message << std::flush;
  // No destructors or atexit handlers: the main thread may be mid-stage, and a
  // stage that was not committed is simply redone by the next run.
  std::_Exit(128 + signal_number);
}

}  // namespace

void InstallStopSignalWatcher() {
  const sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread(Watch).detach();
}

ScopedStoppableRun::ScopedStoppableRun(pipeline::RunControl* control) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_active = control;
}

ScopedStoppableRun::~ScopedStoppableRun() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_active = nullptr;
}

}  // namespace forestinv::app
