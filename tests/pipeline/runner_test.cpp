// The runner's up-to-date rules, atomic commits and failure handling, on three
// toy stages chained alpha → beta → gamma whose outputs are easy to check.
#include "forestinv/pipeline/runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "forestinv/core/error.hpp"
#include "forestinv/pipeline/manifest.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;
using ::testing::HasSubstr;

std::map<std::string, int> g_runs;          // runs per stage in this process
std::string g_fail_stage;                    // this stage throws
std::string g_hang_stage;                    // this stage writes partial output, then waits to be killed
std::string g_hang_marker;                   // file the hanging stage creates once it is mid-run

class ToyStage : public Stage {
 public:
  ToyStage(std::string name, std::string input, std::string param_key)
      : name_(std::move(name)), input_(std::move(input)), param_key_(std::move(param_key)) {}
  std::string_view Name() const override { return name_; }
  std::string_view Description() const override { return "toy stage"; }
  std::vector<std::string> Inputs(InputKind /*kind*/) const override { return {input_}; }
  std::vector<std::string> Outputs() const override { return {name_ + "/out.txt"}; }
  nlohmann::json Params(const config::Config& config) const override {
    return {{param_key_, config.ToJson()["input"][param_key_]}};
  }
  int Version() const override { return 1; }
  StageResult Run(const StageContext& context) const override {
    ++g_runs[name_];
    const std::string text = ReadFile(context.InputPath(input_)) + "|" + name_ + ":" +
                             Params(*context.config).dump();
    if (name_ == g_hang_stage) {
      WriteFile(context.OutputPath("out.txt"), "partial");
      WriteFile(g_hang_marker, "mid-run");
      for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    if (name_ == g_fail_stage) throw Error("simulated failure");
    WriteFile(context.OutputPath("out.txt"), text);
    StageResult result;
    result.metrics["bytes"] = text.size();
    return result;
  }

 private:
  std::string name_, input_, param_key_;
};

StageList ToyStages() {
  StageList stages;
  stages.push_back(std::make_unique<ToyStage>("alpha", kLogInput, "min_range_m"));
  stages.push_back(std::make_unique<ToyStage>("beta", "alpha/out.txt", "max_imu_gap_s"));
  stages.push_back(std::make_unique<ToyStage>("gamma", "beta/out.txt", "lidar_topic"));
  return stages;
}

class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_runs.clear();
    g_fail_stage.clear();
    g_hang_stage.clear();
    log_ = dir_ / "survey.log";
    WriteFile(log_, "survey-bytes");
    request_.work_dir = dir_ / "work";
    request_.log_path = log_;
  }
  RunReport RunWith(const config::Config& config) { return Runner(stages_, config).Run(request_); }

  ScratchDir dir_;
  std::string log_;
  StageList stages_ = ToyStages();
  RunRequest request_;
};

TEST_F(RunnerTest, FirstRunRunsAllAndSecondRunDoesNothing) {
  const config::Config config;
  RunReport first = RunWith(config);
  EXPECT_THAT(first.ran, ::testing::ElementsAre("alpha", "beta", "gamma"));
  EXPECT_EQ(first.plan[0].reason, "never run");
  EXPECT_THAT(ReadFile(request_.work_dir + "/gamma/out.txt"),
              HasSubstr("survey-bytes|alpha:{\"min_range_m\":0.3}|beta:"));

  RunReport second = RunWith(config);
  EXPECT_TRUE(second.ran.empty());
  for (const auto& p : second.plan) EXPECT_EQ(p.reason, "up to date") << p.name;
  EXPECT_EQ(g_runs["alpha"], 1);

  const Manifest m = Manifest::Load(request_.work_dir + "/manifest.json");
  EXPECT_EQ(m.stages.at("gamma").status, "ok");
  EXPECT_GT(m.stages.at("gamma").metrics.at("bytes").get<int>(), 0);
  EXPECT_TRUE(std::filesystem::exists(request_.work_dir + "/config.resolved.json"));
  EXPECT_TRUE(std::filesystem::exists(request_.work_dir + "/logs/alpha.log"));
}

TEST_F(RunnerTest, ChangingOneStagesOptionRerunsItAndLaterStagesOnly) {
  config::Config config;
  RunWith(config);
  config.input.max_imu_gap_s = 0.25;  // beta's parameter
  RunReport report = RunWith(config);
  EXPECT_THAT(report.ran, ::testing::ElementsAre("beta", "gamma"));
  EXPECT_EQ(report.plan[0].reason, "up to date");
  EXPECT_THAT(report.plan[1].reason, HasSubstr("params changed: max_imu_gap_s"));
  EXPECT_THAT(report.plan[2].reason, HasSubstr("input beta/out.txt regenerated"));
  EXPECT_EQ(g_runs["alpha"], 1);
  EXPECT_EQ(g_runs["beta"], 2);
}

TEST_F(RunnerTest, ChangedLogMakesEveryStageStale) {
  RunWith(config::Config());
  WriteFile(log_, "a different survey");
  RunReport report = RunWith(config::Config());
  EXPECT_EQ(report.ran.size(), 3u);
  EXPECT_EQ(report.plan[0].reason, "survey log changed");
}

TEST_F(RunnerTest, TamperedOutputIsDetected) {
  RunWith(config::Config());
  WriteFile(request_.work_dir + "/beta/out.txt", "edited by hand");
  RunReport report = RunWith(config::Config());
  EXPECT_THAT(report.ran, ::testing::ElementsAre("beta", "gamma"));
  EXPECT_THAT(report.plan[1].reason, HasSubstr("output beta/out.txt changed"));
}

TEST_F(RunnerTest, DryRunSaysWhatWouldRunAndTouchesNothing) {
  request_.dry_run = true;
  RunReport report = RunWith(config::Config());
  EXPECT_TRUE(report.ran.empty());
  EXPECT_TRUE(report.plan[2].will_run);
  EXPECT_THAT(report.plan[2].reason, HasSubstr("never run"));
  EXPECT_FALSE(std::filesystem::exists(request_.work_dir));
}

TEST_F(RunnerTest, FromToAndForceSelectStages) {
  RunWith(config::Config());
  request_.from = "beta";
  request_.to = "beta";
  request_.force = true;
  RunReport report = RunWith(config::Config());
  EXPECT_THAT(report.ran, ::testing::ElementsAre("beta"));
  // gamma was not selected, so it is stale now and the next full run catches up.
  request_ = RunRequest{request_.work_dir, log_, "", "", false, false};
  EXPECT_THAT(RunWith(config::Config()).ran, ::testing::ElementsAre("gamma"));
  request_.from = "delta";
  EXPECT_THROW(RunWith(config::Config()), Error);
}

TEST_F(RunnerTest, FailedStageKeepsPreviousOutputsAndRecordsError) {
  RunWith(config::Config());
  const std::string before = ReadFile(request_.work_dir + "/gamma/out.txt");
  config::Config config;
  config.input.lidar_topic = "/points";
  g_fail_stage = "gamma";
  try {
    RunWith(config);
    FAIL() << "expected the stage failure to propagate";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("gamma: simulated failure"));
  }
  EXPECT_EQ(ReadFile(request_.work_dir + "/gamma/out.txt"), before);
  const Manifest m = Manifest::Load(request_.work_dir + "/manifest.json");
  EXPECT_EQ(m.stages.at("gamma").status, "failed");
  EXPECT_THAT(m.stages.at("gamma").error, HasSubstr("simulated failure"));
  g_fail_stage.clear();
  RunReport report = RunWith(config);
  EXPECT_THAT(report.ran, ::testing::ElementsAre("gamma"));
  EXPECT_THAT(report.plan[2].reason, HasSubstr("previous run failed"));
}

TEST_F(RunnerTest, MissingInputNamesTheStageToRunFirst) {
  request_.from = request_.to = "gamma";
  request_.force = true;
  try {
    RunWith(config::Config());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("gamma: missing input"));
    EXPECT_THAT(e.what(), HasSubstr("forestinv beta"));
  }
}

TEST_F(RunnerTest, SigkillMidStageLeavesPreviousOutputsAndNoOkRecord) {
  RunWith(config::Config());
  const std::string before = ReadFile(request_.work_dir + "/gamma/out.txt");
  g_hang_stage = "gamma";
  g_hang_marker = dir_ / "marker";
  config::Config config;
  config.input.lidar_topic = "/other";  // makes gamma stale
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    try {
      Runner(stages_, config).Run(request_);
    } catch (...) {
    }
    _exit(3);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(g_hang_marker) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(std::filesystem::exists(g_hang_marker)) << "child never reached gamma";
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  EXPECT_EQ(ReadFile(request_.work_dir + "/gamma/out.txt"), before);
  const Manifest m = Manifest::Load(request_.work_dir + "/manifest.json");
  EXPECT_NE(m.stages.at("gamma").status, "ok");
  EXPECT_EQ(m.stages.at("beta").status, "ok");

  g_hang_stage.clear();
  RunReport report = RunWith(config);
  EXPECT_THAT(report.ran, ::testing::ElementsAre("gamma"));
  EXPECT_THAT(report.plan[2].reason, HasSubstr("previous run running"));
  EXPECT_THAT(ReadFile(request_.work_dir + "/gamma/out.txt"), HasSubstr("/other"));
}

}  // namespace
}  // namespace forestinv::pipeline
