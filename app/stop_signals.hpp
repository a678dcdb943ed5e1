#pragma once
// SIGINT and SIGTERM: a pipeline run stops between commits and says where
// (pipeline::RunControl); any other command stops at once. Either way the exit
// status is 128 + the signal number, as a shell reports a signalled process.
#include "forestinv/pipeline/runner.hpp"

namespace forestinv::app {

// Blocks SIGINT and SIGTERM in this thread and every thread started after it
// (call it first in main) and starts the thread that waits for them.
void InstallStopSignalWatcher();

// Registers the run that a signal stops (nullptr: none) for the lifetime of
// this object.
class ScopedStoppableRun {
 public:
  explicit ScopedStoppableRun(pipeline::RunControl* control);
  ~ScopedStoppableRun();
  ScopedStoppableRun(const ScopedStoppableRun&) = delete;
  ScopedStoppableRun& operator=(const ScopedStoppableRun&) = delete;
};

}  // namespace forestinv::app
