#pragma once
// Runs stages in order, skipping those that are up to date (ARCHITECTURE.md
// §3): a stage is up to date when its record is ok, its version and params
// hash match, its inputs' fingerprints equal those it read last time, and its
// outputs exist unchanged.
#include <string>
#include <vector>

#include "forestinv/config/config.hpp"
#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

struct RunRequest {
  std::string work_dir;
  // The survey log; empty takes the one recorded in the manifest.
  std::string log_path;
  // First and last stage to consider (names); empty means the first / the last.
  std::string from, to;
  bool force = false;    // run the selected stages even when up to date
  bool dry_run = false;  // plan only: say what would run and why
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
