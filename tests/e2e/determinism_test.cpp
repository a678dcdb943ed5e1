// Same input and options, same bytes (issue 9 "Determinism"): the simulated
// demo (demo-small, shortened) simulated on 1 and on 2 threads, and run on 1
// and on 2 threads, twice each. Every file the simulator and the stages write
// is compared byte for byte (by hash), except the two that record timings:
// report/report.html (stage durations) and odometry/diagnostics.csv (per-scan
// milliseconds); sim_config.json is compared without the thread count it
// records.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "e2e/e2e_support.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

namespace fs = std::filesystem;
using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;

// A JSON record of the options used, without the thread count it records.
std::string WithoutThreads(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  std::function<void(nlohmann::json&)> drop = [&](nlohmann::json& v) {
    if (!v.is_object()) return;
    v.erase("threads");
    for (auto& [key, child] : v.items()) drop(child);
  };
  drop(j);
  return j.dump();
}

std::map<std::string, std::string> FileHashes(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string bytes = testing::ReadFile(e.path().string());
    if (e.path().filename() == "sim_config.json") bytes = WithoutThreads(bytes);
    out[fs::relative(e.path(), dir).string()] = HashHex(HashString(bytes));
  }
  return out;
}

TEST(DeterminismTest, SimulatedDemoGivesTheSameBytesOnOneAndTwoThreadsRunTwice) {
  ScratchDir dir;
  const std::string simulate = "--quiet simulate --preset demo-small --seed 5 --set platform.duration_s=3 "
                               "--set scene.plot_size_x_m=10 --set scene.plot_size_y_m=10 --set scene.margin_m=2";
  for (const int threads : {1, 2}) {
    const auto r = RunForestinv(simulate + " --threads " + std::to_string(threads) + " --out " +
                                e2e::Quote(dir / ("sim" + std::to_string(threads))));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto simulated = FileHashes(dir / "sim1");
  EXPECT_GE(simulated.size(), 5u);
  EXPECT_EQ(FileHashes(dir / "sim2"), simulated) << "simulate depends on --threads";

  std::map<std::string, std::string> first;
  for (const std::string run : {"1a", "2a", "1b", "2b"}) {
    const std::string work = dir / ("work" + run);
    const auto r = RunForestinv("--quiet " + e2e::RunArguments(dir / "sim1/survey.bag", work) + " --threads " +
                                run.substr(0, 1));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto outputs = e2e::DeterministicOutputs(work);
    if (first.empty()) {
      first = outputs;
      EXPECT_GE(first.size(), 15u) << "too few outputs to mean anything";
    } else {
      EXPECT_EQ(outputs, first) << "run " << run << " differs from run 1a";
    }
  }
}

}  // namespace
}  // namespace forestinv
