#include "forestinv/pipeline/work_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;

TEST(WorkDirTest, CommitReplacesTheStageFolderWhole) {
  ScratchDir dir;
  const WorkDir work(dir / "work");
  work.Create();
  std::string tmp = work.PrepareTempStageDir("cluster");
  WriteFile(tmp + "/a.txt", "one");
  WriteFile(tmp + "/stale.txt", "only in the first run");
  work.CommitStageDir("cluster");
  EXPECT_EQ(ReadFile(work.StageDir("cluster") + "/a.txt"), "one");

  tmp = work.PrepareTempStageDir("cluster");
  WriteFile(tmp + "/a.txt", "two");
  work.CommitStageDir("cluster");
  EXPECT_EQ(ReadFile(work.StageDir("cluster") + "/a.txt"), "two");
  // Nothing of the previous run survives next to the new outputs.
  EXPECT_FALSE(std::filesystem::exists(work.StageDir("cluster") + "/stale.txt"));
  EXPECT_FALSE(std::filesystem::exists(work.TempStageDir("cluster")));
}

TEST(WorkDirTest, PrepareRemovesLeftoversOfAKilledRun) {
  ScratchDir dir;
  const WorkDir work(dir / "work");
  work.Create();
  std::string tmp = work.PrepareTempStageDir("segment");
  WriteFile(tmp + "/half.bin", "half");
  tmp = work.PrepareTempStageDir("segment");
  EXPECT_TRUE(std::filesystem::is_empty(tmp));
}

TEST(WorkDirTest, AtomicWriteLeavesNoTempFile) {
  ScratchDir dir;
  WriteFileAtomic(dir / "m.json", "{}");
  WriteFileAtomic(dir / "m.json", "{\"a\":1}");
  EXPECT_EQ(ReadFile(dir / "m.json"), "{\"a\":1}");
  EXPECT_FALSE(std::filesystem::exists(dir / "m.json.tmp"));
}

}  // namespace
}  // namespace forestinv::pipeline
