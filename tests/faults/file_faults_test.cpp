// The files around a run going wrong: the log missing, empty or a directory,
// the config not JSON, naming an unknown key or a directory, the work
// directory a file, the work directory's manifest damaged.
#include "faults/fault_fixture.hpp"

namespace forestinv::faults {
namespace {

class FileFaultTest : public FaultTest {
 protected:
  void ExpectFaultThenResume(const std::string& log, const std::string& extra, const std::string& problem) {
    const std::string work = CopyOf(in_.map_work);
    const Outputs before = e2e::DeterministicOutputs(work);
    ExpectCleanFailure(Run(log, work, extra), work, before, problem);
    const auto r = Run(in_.map_las, work);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(e2e::DeterministicOutputs(work), before);
  }
};

TEST_F(FileFaultTest, MissingLog) {
  ExpectFaultThenResume(dir_ / "nowhere.bag", "", "nowhere.bag: no such file");
}

TEST_F(FileFaultTest, ZeroByteMap) {
  const std::string map = dir_ / "empty.pcd";
  testing::WriteFile(map, "");
  ExpectFaultThenResume(map, "", "empty.pcd: ");
}

TEST_F(FileFaultTest, DirectoryWhereTheLogShouldBe) {
  const std::string log = dir_ / "survey.bag";
  fs::create_directories(log);
  ExpectFaultThenResume(log, "", "survey.bag: not a survey log \\(a directory");
}

TEST_F(FileFaultTest, DirectoryWhereTheMapShouldBe) {
  const std::string map = dir_ / "map.las";
  fs::create_directories(map);
  ExpectFaultThenResume(map, "", "map.las: ");
}

// Caught by the command line itself (CLI11's ExistingFile), before any work:
// a usage error, so its own exit code and a pointer to --help.
TEST_F(FileFaultTest, DirectoryWhereTheConfigShouldBe) {
  const std::string work = CopyOf(in_.map_work);
  const Outputs before = e2e::DeterministicOutputs(work);
  const std::string manifest = testing::ReadFile(work + "/manifest.json");
  const auto r = Run(in_.map_las, work, "--config " + e2e::Quote(dir_.path().string()));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, ::testing::StartsWith("--config: File is actually a directory: " + dir_.path().string()));
  EXPECT_EQ(testing::ReadFile(work + "/manifest.json"), manifest);
  EXPECT_EQ(e2e::DeterministicOutputs(work), before);
}

TEST_F(FileFaultTest, ConfigThatIsNotJson) {
  const std::string config = dir_ / "plot.json";
  testing::WriteFile(config, "{\"cluster\": {\"tolerance_m\": 0.1,}\n");
  ExpectFaultThenResume(in_.map_las, "--config " + e2e::Quote(config), "plot.json: not valid JSON");
}

TEST_F(FileFaultTest, ConfigWithAnUnknownKey) {
  const std::string config = dir_ / "plot.json";
  testing::WriteFile(config, "{\"cluster\": {\"tolerence_m\": 0.1}}\n");
  ExpectFaultThenResume(in_.map_las, "--config " + e2e::Quote(config), "cluster.tolerence_m: unknown key");
}

TEST_F(FileFaultTest, WorkDirectoryIsAFile) {
  const std::string work = dir_ / "work.txt";
  testing::WriteFile(work, "not a folder");
  const auto r = Run(in_.map_las, work);
  ExpectCleanFailure(r, dir_ / "none", {}, "work.txt: cannot create folder \\(Not a directory\\)");
  EXPECT_EQ(testing::ReadFile(work), "not a folder");
}

TEST_F(FileFaultTest, DamagedManifestIsNamedAndDeletingItStartsOver) {
  const std::string work = CopyOf(in_.map_work);
  const Outputs before = e2e::DeterministicOutputs(work);
  std::string manifest = testing::ReadFile(work + "/manifest.json");
  manifest.resize(manifest.size() / 2);  // half a manifest (forestinv itself writes it by rename)
  testing::WriteFile(work + "/manifest.json", manifest);
  auto r = Run(in_.map_las, work);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(e2e::CountLines(r.output), 1) << r.output;
  EXPECT_THAT(r.output, ::testing::ContainsRegex("^forestinv: error: .*work/manifest.json: corrupt manifest .*; "
                                                 "delete it to start this work folder afresh"));
  EXPECT_EQ(testing::ReadFile(work + "/manifest.json"), manifest) << "the damaged manifest was touched";
  EXPECT_EQ(e2e::DeterministicOutputs(work), before);
  // As the message says.
  fs::remove(work + "/manifest.json");
  r = Run(in_.map_las, work);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(e2e::DeterministicOutputs(work), before);
}

}  // namespace
}  // namespace forestinv::faults
