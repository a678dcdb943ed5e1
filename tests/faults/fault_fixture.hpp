#pragma once
// The fault catalogue's common ground (tests/faults/*_test.cpp): a tiny
// simulated survey as a ROS 1 bag, the same survey as a ROS 2 MCAP folder, its
// truth map as LAS, and a finished `run` on the bag and on the map. ctest runs
// every test in its own process, so these are made once per build of the
// binary, in a cache folder under the temp dir guarded by a lock, not once per
// test. Each fault then checks the same contract (ExpectCleanFailure,
// ExpectResumes): a non-zero exit with one line "forestinv: error: ..." that
// says what and where, no output damaged and no stage looking complete that
// is not, and the next run with the fault removed finishing the job.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include "e2e/e2e_support.hpp"
#include "forestinv/core/hashing.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/ros2_writer.hpp"
#include "support/test_support.hpp"

namespace forestinv::faults {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::RunCommand;
using testing::RunForestinv;

struct FaultInputs {
  std::string bag;       // sim/survey.bag: 3 s of MID360 over a 10 × 10 m plot
  std::string mcap;      // the same survey as a ROS 2 bag folder (MCAP, zstd chunks)
  std::string map_las;   // the simulator's truth map as LAS 1.4
  std::string bag_work;  // a finished `run` on `bag`
  std::string map_work;  // a finished `run` on `map_las`
};

namespace detail {

inline void MakeInputs(const std::string& dir) {
  fs::create_directories(dir);
  const std::string error = e2e::SimulateTinySurvey(dir + "/sim", 23, 3.0);
  if (!error.empty()) throw std::runtime_error("simulate failed: " + error);
  io::ConvertRosbagToRos2(dir + "/sim/survey.bag", dir + "/mcap", io::Ros2WriterOptions{});
  io::WritePointCloud(dir + "/map.las", io::ReadPointCloud(dir + "/sim/truth_map.pcd"));
  for (const auto& [log, work] : {std::pair<std::string, std::string>{"/sim/survey.bag", "/bag_work"},
                                  {"/map.las", "/map_work"}}) {
    const CommandResult r = RunForestinv("--quiet " + e2e::RunArguments(dir + log, dir + work));
    if (r.exit_code != 0) throw std::runtime_error("reference run on " + log + " failed: " + r.output);
  }
}

}  // namespace detail

// Made on first use in this process, or found made by another test process.
inline const FaultInputs& Inputs() {
  static const FaultInputs inputs = [] {
    // Keyed by the binary, so a rebuild makes them anew.
    const Fingerprint fp = FingerprintPath(FORESTINV_BINARY);
    const std::string key = HashHex(HashString(fp.head_tail_hash + std::to_string(fp.mtime_ns) + FORESTINV_SOURCE_DIR));
    // One folder per build tree: suites of two builds (a sanitizer build and
    // the Release one, say) running at once must not clear each other's
    // inputs (on 2026-12-24 that failed 39 fault tests of the other suite).
    const fs::path base = fs::temp_directory_path() / ("forestinv-faults-" + std::to_string(getuid())) /
                          HashHex(HashString(FORESTINV_BINARY));
    fs::create_directories(base);
    const fs::path dir = base / key;
    const int lock = open((base.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0600);
    if (lock < 0 || flock(lock, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + base.string() + ".lock");
    if (!fs::exists(dir / "done")) {
      for (const auto& old : fs::directory_iterator(base)) fs::remove_all(old.path());  // earlier builds'
      detail::MakeInputs(dir.string());
      testing::WriteFile((dir / "done").string(), "");
    }
    flock(lock, LOCK_UN);
    close(lock);
    const std::string d = dir.string();
    return FaultInputs{d + "/sim/survey.bag", d + "/mcap", d + "/map.las", d + "/bag_work", d + "/map_work"};
  }();
  return inputs;
}

// Outputs of every stage, by relative path (see e2e::DeterministicOutputs).
using Outputs = std::map<std::string, std::string>;

class FaultTest : public ::testing::Test {
 protected:
  const FaultInputs& in_ = Inputs();
  testing::ScratchDir dir_;

  // A copy of a finished work directory; cp -a keeps the mtimes the manifest
  // fingerprinted, so the copy is up to date.
  std::string CopyOf(const std::string& work) {
    const std::string copy = dir_ / "work";
    const CommandResult r = RunCommand("cp -a " + e2e::Quote(work) + " " + e2e::Quote(copy));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return copy;
  }
  // A copy of `from` to change, named `name` in the scratch dir.
  std::string Copy(const std::string& from, const std::string& name) {
    const std::string to = dir_ / name;
    fs::copy(from, to, fs::copy_options::recursive);
    return to;
  }
  CommandResult Run(const std::string& log, const std::string& work, const std::string& extra = "") {
    return RunForestinv("--quiet " + e2e::RunArguments(log, work) + " " + extra);
  }
};

// The failure half of the contract: exit 1, exactly one line, the error
// matching `problem` (a regex), and the work directory's outputs as they
// were before (`before`, empty for a new work directory) with no stage
// looking complete that is not and no leftovers in .tmp/.
inline void ExpectCleanFailure(const CommandResult& r, const std::string& work, const Outputs& before,
                               const std::string& problem) {
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(e2e::CountLines(r.output), 1) << r.output;
  EXPECT_THAT(r.output, ::testing::StartsWith("forestinv: error: "));
  EXPECT_THAT(r.output, ::testing::ContainsRegex(problem));
  if (!fs::exists(work)) return;
  EXPECT_EQ(e2e::DeterministicOutputs(work), before) << "outputs changed by a failed run";
  if (fs::exists(work + "/manifest.json")) {
    EXPECT_EQ(e2e::CheckNoStageLooksFalselyComplete(work), "");
  }
  if (fs::exists(work + "/.tmp")) {
    EXPECT_TRUE(fs::is_empty(work + "/.tmp")) << "leftovers in .tmp/";
  }
}

// The resume half: `run` on `log` in `work` succeeds, every stage is ok and
// the outputs are a clean run's (`reference`).
inline void ExpectResumes(const CommandResult& r, const std::string& work, const std::string& reference) {
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& [stage, status] : e2e::StageStatuses(work)) EXPECT_EQ(status, "ok") << stage;
  EXPECT_EQ(e2e::DeterministicOutputs(work), e2e::DeterministicOutputs(reference));
}

}  // namespace forestinv::faults
