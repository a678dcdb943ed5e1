#include "stop_signals.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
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

int g_pipe[2] = {-1, -1};

// Runs in whichever thread the kernel picks, so it only hands the signal on
// (write(2) is async-signal-safe); a handler, unlike a signal mask, also covers
// threads that libraries started before main().
void OnStopSignal(int signal_number) {
  const int saved_errno = errno;
  const char byte = static_cast<char>(signal_number);
  [[maybe_unused]] const ssize_t n = write(g_pipe[1], &byte, 1);
  errno = saved_errno;
}

// A dedicated thread takes the signals from the pipe, so what it does need not
// be async-signal-safe: it can wait for a commit and write the manifest.
void Watch() {
  char byte = 0;
  for (;;) {
    const ssize_t n = read(g_pipe[0], &byte, 1);
    if (n == 1) break;
    if (n < 0 && errno == EINTR) continue;
    return;  // cannot happen while the write end is open
  }
  const int signal_number = byte;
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
  if (pipe2(g_pipe, O_CLOEXEC) != 0) return;  // keep the default: die at once
  std::thread(Watch).detach();
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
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
