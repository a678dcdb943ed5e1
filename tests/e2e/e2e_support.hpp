#pragma once
// Helpers shared by the end-to-end tests in this folder: a tiny simulated
// survey, running the binary in the background, the work directory's files.
// Header-only: the e2e module builds its *_test.cpp files only.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "forestinv/core/hashing.hpp"
#include "forestinv/pipeline/manifest.hpp"
#include "forestinv/pipeline/stages.hpp"
#include "support/test_support.hpp"

namespace forestinv::e2e {

inline std::string Quote(const std::string& s) { return "'" + s + "'"; }

// A 10 × 10 m birch plot and a few seconds of MID360 loop: survey.bag,
// truth_map.pcd, trees.csv ... in `out`. Returns "" or the simulator's output
// on failure.
inline std::string SimulateTinySurvey(const std::string& out, int seed, double duration_s = 4.0) {
  const auto r = testing::RunForestinv(
      "--quiet simulate --preset demo-small --seed " + std::to_string(seed) +
      " --set platform.duration_s=" + std::to_string(duration_s) +
      " --set scene.plot_size_x_m=10 --set scene.plot_size_y_m=10 --set scene.margin_m=2 --out " + Quote(out));
  return r.exit_code == 0 ? std::string() : r.output;
}

// `run` arguments for a simulated survey: the simulator's LiDAR–IMU extrinsic
// and its plot boundary; `log` is survey.bag or truth_map.pcd.
inline std::string RunArguments(const std::string& log, const std::string& work) {
  return "run " + Quote(log) + " --work " + Quote(work) +
         " --set 'input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]'"
         " --set 'report.boundary_xy_m=[-5,-5,5,-5,5,5,-5,5]'";
}

// A forestinv process started with `arguments` (shell-quoted), its output in
// `output_path`, `env` ("NAME=value ...") added to its environment.
inline pid_t StartForestinv(const std::string& arguments, const std::string& output_path,
                            const std::string& env = "") {
  const std::string command = "exec env " + env + " " + Quote(FORESTINV_BINARY) + " " + arguments + " > " +
                              Quote(output_path) + " 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

struct WaitResult {
  bool exited = false;
  int exit_code = -1;
  int signal = 0;  // the signal that ended it, when it did not exit
};

inline WaitResult Wait(pid_t pid) {
  int status = 0;
  WaitResult r;
  if (waitpid(pid, &status, 0) != pid) return r;
  r.exited = WIFEXITED(status);
  if (r.exited) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

// Each stage's status in work/manifest.json (empty when absent or unreadable).
inline std::map<std::string, std::string> StageStatuses(const std::string& work) {
  std::map<std::string, std::string> out;
  try {
    const auto m = pipeline::Manifest::Load(work + "/manifest.json");
    for (const auto& [name, r] : m.stages) out[name] = r.status;
  } catch (const std::exception&) {
  }
  return out;
}

// Relative path → contents hash of every file the stages wrote, leaving out
// the ones that carry timings (report.html, odometry/diagnostics.csv).
inline std::map<std::string, std::string> DeterministicOutputs(const std::string& work) {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> out;
  for (const auto& stage : pipeline::Stages()) {
    const fs::path dir = fs::path(work) / std::string(stage->Name());
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (!e.is_regular_file()) continue;
      const std::string rel = fs::relative(e.path(), work).string();
      if (rel == "report/report.html" || rel == "odometry/diagnostics.csv") continue;
      out[rel] = HashHex(HashString(testing::ReadFile(e.path().string())));
    }
  }
  return out;
}

// "" when every stage recorded ok has all its outputs in place and unchanged
// (a half-written stage never looks complete); otherwise what is wrong.
inline std::string CheckNoStageLooksFalselyComplete(const std::string& work) {
  namespace fs = std::filesystem;
  pipeline::Manifest m;
  try {
    m = pipeline::Manifest::Load(work + "/manifest.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  std::string problems;
  for (const auto& stage : pipeline::Stages()) {
    const auto it = m.stages.find(std::string(stage->Name()));
    if (it == m.stages.end() || it->second.status != "ok") continue;
    for (const auto& output : stage->Outputs()) {
      const std::string path = work + "/" + output;
      const auto rec = it->second.outputs.find(output);
      if (!fs::exists(path)) {
        problems += it->first + " is ok but " + output + " is missing; ";
      } else if (rec == it->second.outputs.end() || rec->second != FingerprintPath(path)) {
        problems += it->first + " is ok but " + output + " differs from its record; ";
      }
    }
  }
  return problems;
}

inline int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace forestinv::e2e
