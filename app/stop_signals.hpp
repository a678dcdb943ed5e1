#pragma once
// SIGINT and SIGTERM: a pipeline run stops between commits and says where
// (pipeline::RunControl); any other command stops at once. Either way the exit
// status is 128 + the signal number, as a shell reports a signalled process.
#include "forestinv/pipeline/runner.hpp"

namespace forestinv::app {

// Installs the SIGINT and SIGTERM handlers and starts the thread that acts on
// them (call it first in main).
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
