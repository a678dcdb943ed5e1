// Faults of a whole `run` (issue 8 "Faults", issue 9's catalogue): SIGKILL at
// several points, including the narrow windows of a commit, then a rerun that
// finishes with the same outputs as an uninterrupted run; SIGTERM and SIGINT
// stopping cleanly, saying where, and the next run resuming; an unwritable work
// directory and a full disk giving one clear line and no corrupt stage.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "e2e/e2e_support.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

namespace fs = std::filesystem;
using ::forestinv::testing::ReadFile;
using ::forestinv::testing::RunCommand;
using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;
using ::testing::Not;

const std::vector<std::string> kStages = {"odometry", "segment", "normalize-dem", "cluster", "fit-dbh", "report"};

// Sends `signal` once a stage at or after `stage` is running (polling the
// manifest), or not at all when the run ends first. Returns how it ended and
// the stage that was running when the signal went.
struct KillResult {
  e2e::WaitResult wait;
  std::string running;  // "" when the run had ended by itself
  std::string output;
};

KillResult RunAndSignalDuring(const std::string& arguments, const std::string& work, const std::string& stage,
                              int signal, const std::string& output_path) {
  const pid_t pid = e2e::StartForestinv(arguments, output_path);
  const auto first = std::find(kStages.begin(), kStages.end(), stage);
  KillResult result;
  while (true) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {  // ended before the stage was seen running
      result.wait.exited = WIFEXITED(status);
      result.wait.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      result.output = ReadFile(output_path);
      return result;
    }
    const auto statuses = e2e::StageStatuses(work);
    for (auto it = first; it != kStages.end() && result.running.empty(); ++it) {
      const auto s = statuses.find(*it);
      if (s != statuses.end() && s->second == "running") result.running = *it;
    }
    if (!result.running.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, signal);
  result.wait = e2e::Wait(pid);
  result.output = ReadFile(output_path);
  return result;
}

class RunFaultsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string error = e2e::SimulateTinySurvey(dir_ / "sim", 11);
    ASSERT_EQ(error, "");
  }
  std::string Bag() const { return dir_ / "sim/survey.bag"; }
  std::string Map() const { return dir_ / "sim/truth_map.pcd"; }
  ScratchDir dir_;
};

TEST_F(RunFaultsTest, SigkillAnywhereThenRerunGivesTheOutputsOfAnUninterruptedRun) {
  const std::string reference = dir_ / "reference", work = dir_ / "work", log = dir_ / "out.txt";
  auto r = RunForestinv("--quiet " + e2e::RunArguments(Bag(), reference));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto expected = e2e::DeterministicOutputs(reference);
  ASSERT_GE(expected.size(), 15u);

  const std::string args = "--quiet " + e2e::RunArguments(Bag(), work);
  int kills = 0;
  auto check_killed = [&](const e2e::WaitResult& w, const std::string& where) {
    if (w.signal == SIGKILL) ++kills;
    EXPECT_EQ(e2e::CheckNoStageLooksFalselyComplete(work), "") << "after SIGKILL " << where;
  };
  // In the middle of stages, by timing: wherever the kill lands is a valid point.
  for (const std::string stage : {"odometry", "segment"}) {
    const KillResult k = RunAndSignalDuring(args, work, stage, SIGKILL, log);
    check_killed(k.wait, "during " + k.running);
    std::cout << "SIGKILL landed in " << (k.running.empty() ? "(run had ended)" : k.running) << "\n";
  }
  // In the windows of a commit, by the runner's test hook.
  for (const std::string point :
       {"normalize-dem:mid-commit", "cluster:after-commit", "fit-dbh:before-commit", "report:mid-commit"}) {
    const pid_t pid = e2e::StartForestinv(args, log, "FORESTINV_TEST_KILL_AT=" + point);
    const e2e::WaitResult w = e2e::Wait(pid);
    EXPECT_EQ(w.signal, SIGKILL) << point << ": " << ReadFile(log);
    check_killed(w, "at " + point);
    EXPECT_NE(e2e::StageStatuses(work)[point.substr(0, point.find(':'))], "ok") << point;
  }
  EXPECT_GE(kills, 5);

  r = RunForestinv(args);  // the rerun finishes the job
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& [stage, status] : e2e::StageStatuses(work)) EXPECT_EQ(status, "ok") << stage;
  EXPECT_EQ(e2e::DeterministicOutputs(work), expected);
  EXPECT_TRUE(fs::is_empty(work + "/.tmp")) << "leftovers in .tmp/";
  r = RunForestinv(args);
  EXPECT_THAT(r.output, HasSubstr("nothing to do"));
}

TEST_F(RunFaultsTest, SigkillMidCommitThenTheNextRunPutsThePreviousOutputsBack) {
  const std::string work = dir_ / "work", log = dir_ / "out.txt";
  const std::string args = "--quiet " + e2e::RunArguments(Map(), work);
  auto r = RunForestinv(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto expected = e2e::DeterministicOutputs(work);
  // Killed between moving the previous outputs aside and moving the new ones
  // in: the next run puts the previous ones back before anything else.
  const pid_t pid = e2e::StartForestinv(args + " --force --from cluster", log, "FORESTINV_TEST_KILL_AT=cluster:mid-commit");
  EXPECT_EQ(e2e::Wait(pid).signal, SIGKILL) << ReadFile(log);
  EXPECT_FALSE(fs::exists(work + "/cluster")) << "the hook fired before the previous outputs were moved";
  EXPECT_EQ(e2e::CheckNoStageLooksFalselyComplete(work), "");
  r = RunForestinv(args + " --to normalize-dem");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(e2e::DeterministicOutputs(work), expected) << "cluster/ not restored";
  r = RunForestinv(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(e2e::DeterministicOutputs(work), expected);
  EXPECT_TRUE(fs::is_empty(work + "/.tmp")) << "leftovers in .tmp/";
}

TEST_F(RunFaultsTest, SigtermAndSigintStopCleanlySayWhereAndTheNextRunResumes) {
  const std::string work = dir_ / "work", log = dir_ / "out.txt";
  const std::string args = "--quiet " + e2e::RunArguments(Bag(), work);
  KillResult k = RunAndSignalDuring(args, work, "odometry", SIGTERM, log);
  ASSERT_EQ(k.running, "odometry") << k.output;
  EXPECT_TRUE(k.wait.exited);
  EXPECT_EQ(k.wait.exit_code, 128 + SIGTERM);
  EXPECT_THAT(k.output, HasSubstr("stopped by SIGTERM during stage odometry (done: none)"));
  EXPECT_THAT(k.output, HasSubstr("run the same command again to resume"));
  EXPECT_EQ(e2e::CountLines(k.output), 1) << k.output;
  EXPECT_EQ(e2e::StageStatuses(work)["odometry"], "interrupted");

  // SIGINT (Ctrl-C) later on: the stages before it are kept.
  k = RunAndSignalDuring(args, work, "normalize-dem", SIGINT, log);
  ASSERT_FALSE(k.running.empty()) << "the run ended before the signal: " << k.output;
  EXPECT_EQ(k.wait.exit_code, 128 + SIGINT) << k.output;
  EXPECT_THAT(k.output, MatchesRegex(".*stopped by SIGINT (during|before) stage [a-z-]+ \\(done: odometry, "
                                     "segment.*\\).*"));
  const auto statuses = e2e::StageStatuses(work);
  EXPECT_EQ(statuses.at("odometry"), "ok");
  EXPECT_EQ(statuses.at("segment"), "ok");
  EXPECT_EQ(e2e::CheckNoStageLooksFalselyComplete(work), "");

  const auto r = RunForestinv(e2e::RunArguments(Bag(), work));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("odometry: up to date, skipped"));
  EXPECT_THAT(r.output, HasSubstr("segment: up to date, skipped"));
  EXPECT_THAT(r.output, HasSubstr("report: " + work + "/report/report.html"));
  for (const auto& [stage, status] : e2e::StageStatuses(work)) EXPECT_EQ(status, "ok") << stage;
}

// Runs forestinv as an unprivileged user when the test runs as root, for whom
// file permissions do not apply.
std::string AsUnprivileged(const std::string& arguments) {
  const std::string binary = e2e::Quote(FORESTINV_BINARY) + " " + arguments;
  return geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " + binary : binary;
}

TEST_F(RunFaultsTest, UnwritableWorkDirectoryIsOneLineErrorAndTouchesNothing) {
  if (RunCommand(AsUnprivileged("--version")).exit_code != 0) {
    GTEST_SKIP() << "running as root and cannot run forestinv as user nobody (no setpriv, or the build tree "
                    "is not readable by others): permission test skipped";
  }
  // A new work directory in a folder the user may not write.
  const std::string locked = dir_ / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                              fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  auto r = RunCommand(AsUnprivileged("--quiet " + e2e::RunArguments(Map(), locked + "/work")));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(locked + "/work: cannot create folder (Permission denied)"));
  EXPECT_EQ(e2e::CountLines(r.output), 1) << r.output;
  EXPECT_FALSE(fs::exists(locked + "/work"));

  // A finished work directory made read-only: a forced rerun changes nothing.
  const std::string work = dir_ / "work";
  r = RunForestinv("--quiet " + e2e::RunArguments(Map(), work));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto before = e2e::DeterministicOutputs(work);
  const std::string manifest = ReadFile(work + "/manifest.json");
  ASSERT_EQ(RunCommand("chmod -R a-w " + e2e::Quote(work)).exit_code, 0);
  r = RunCommand(AsUnprivileged("--quiet " + e2e::RunArguments(Map(), work) + " --force"));
  RunCommand("chmod -R u+w " + e2e::Quote(work));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Permission denied"));
  EXPECT_THAT(r.output, HasSubstr(work));
  EXPECT_EQ(e2e::CountLines(r.output), 1) << r.output;
  EXPECT_EQ(ReadFile(work + "/manifest.json"), manifest);
  EXPECT_EQ(e2e::DeterministicOutputs(work), before);
}

// A tmpfs of `size_kib`, unmounted (lazily) with the object.
class TmpfsMount {
 public:
  TmpfsMount(const std::string& path, uint64_t size_kib) : path_(path) {
    fs::create_directories(path);
    const std::string options = "size=" + std::to_string(size_kib) + "k";
    mounted_ = mount("tmpfs", path.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~TmpfsMount() {
    if (mounted_) umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  bool Resize(uint64_t size_kib) {
    const std::string options = "size=" + std::to_string(size_kib) + "k";
    return mount("tmpfs", path_.c_str(), "tmpfs", MS_REMOUNT, options.c_str()) == 0;
  }

 private:
  std::string path_;
  bool mounted_ = false;
};

uint64_t KibUnder(const std::string& path) {
  uint64_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(path)) {
    if (e.is_regular_file()) bytes += (e.file_size() + 4095) / 4096 * 4096;  // tmpfs rounds up to pages
  }
  return bytes / 1024;
}

TEST_F(RunFaultsTest, FullDiskIsOneLineErrorAndNoCorruptStage) {
  // The reference run tells how much room each stage takes; the disk is then
  // sized to fill up part-way through the cluster stage.
  const std::string reference = dir_ / "reference";
  auto r = RunForestinv("--quiet " + e2e::RunArguments(Map(), reference));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const uint64_t before_cluster = KibUnder(reference + "/segment") + KibUnder(reference + "/normalize-dem") +
                                  KibUnder(reference + "/logs") + 64;
  const uint64_t size_kib = before_cluster + KibUnder(reference + "/cluster") / 2;
  const std::string disk = dir_ / "disk";
  TmpfsMount tmpfs(disk, size_kib);
  if (!tmpfs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root): full-disk test skipped";

  const std::string work = disk + "/work";
  r = RunForestinv("--quiet " + e2e::RunArguments(Map(), work));
  std::cout << "tmpfs of " << size_kib << " KiB: " << r.output;
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, MatchesRegex("forestinv: error: cluster: .*(No space left on device|disk full).*\n"));
  EXPECT_EQ(e2e::CountLines(r.output), 1) << r.output;
  const auto statuses = e2e::StageStatuses(work);
  EXPECT_EQ(statuses.at("segment"), "ok");
  EXPECT_EQ(statuses.at("normalize-dem"), "ok");
  EXPECT_EQ(statuses.at("cluster"), "failed");
  EXPECT_EQ(statuses.count("fit-dbh"), 0u);
  EXPECT_EQ(e2e::CheckNoStageLooksFalselyComplete(work), "");
  EXPECT_FALSE(fs::exists(work + "/cluster"));
  EXPECT_FALSE(fs::exists(work + "/.tmp/cluster")) << "the failed stage's partial outputs take the room";

  // With room again the same command resumes at the failed stage.
  ASSERT_TRUE(tmpfs.Resize(size_kib * 10));
  r = RunForestinv(e2e::RunArguments(Map(), work));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("normalize-dem: up to date, skipped"));
  EXPECT_THAT(r.output, HasSubstr("cluster: previous run failed"));
  EXPECT_EQ(e2e::DeterministicOutputs(work), e2e::DeterministicOutputs(reference));
}

}  // namespace
}  // namespace forestinv
