#pragma once
// Runs stages in order, skipping those that are up to date (ARCHITECTURE.md
// §3): a stage is up to date when its record is ok, its version and params
// hash match, its inputs' fingerprints equal those it read last time, and its
// outputs exist unchanged.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "forestinv/config/config.hpp"
#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

// Lets another thread stop a run cleanly: the CLI's SIGINT/SIGTERM watcher.
// The runner holds the control's lock around every manifest write and stage
// commit, so Stop() waits for one in progress, then records the running stage
// as `interrupted` (its temporary folder is discarded by the next run). From
// then on the run commits nothing: its next commit blocks for good, so the
// caller ends the process once Stop() returns. A stage is therefore either
// committed and recorded `ok`, or not recorded `ok` at all — as with SIGKILL,
// but the manifest says why and the caller can say where.
class RunControl {
 public:
  // Returns where the run stopped: "during stage cluster (done: odometry,
  // segment, normalize-dem)", "before stage report (...)", "after the run".
  std::string Stop(const std::string& why);

  // For the runner: the lock for a manifest write or commit; never returns
  // once the run is stopped.
  std::unique_lock<std::mutex> Hold();
  // For the runner: what Stop() does under the lock; empty when no run is active.
  void SetStopHandler(std::function<std::string(const std::string& why)> handler);

 private:
  std::mutex mutex_;
  std::condition_variable stopped_cv_;
  bool stopped_ = false;
  std::function<std::string(const std::string&)> handler_;
};

struct RunRequest {
  std::string work_dir;
  // The survey log; empty takes the one recorded in the manifest.
  std::string log_path;
  // First and last stage to consider (names); empty means the first / the last.
  std::string from, to;
  bool force = false;    // run the selected stages even when up to date
  bool dry_run = false;  // plan only: say what would run and why
  // Optional: lets another thread stop the run between commits.
  RunControl* control = nullptr;
};

struct StagePlan {
  std::string name;
  bool will_run = false;
  std::string reason;  // "up to date", "never run", "params changed: cluster.eps_m", ...
};

struct RunReport {
  std::vector<StagePlan> plan;
  std::vector<std::string> ran;  // stages that ran (empty on a dry run)
};

class Runner {
 public:
  Runner(const StageList& stages, const config::Config& config);
  // Throws Error (naming the stage) when a stage fails, after recording the
  // failure; the previous outputs of that stage stay in place.
  RunReport Run(const RunRequest& request) const;

 private:
  const StageList& stages_;
  const config::Config& config_;
};

// Threads to use for general.threads (0 = every core).
int ResolveThreads(int threads_option);

}  // namespace forestinv::pipeline
