#pragma once
// Layout of a work directory and the atomic file operations its commits use.
//
//   work/manifest.json  config.resolved.json  logs/<stage>.log
//   work/<stage>/...    outputs of each stage
//   work/.tmp/<stage>/  where a running stage writes
#include <cstdint>
#include <string>

namespace forestinv::pipeline {

class WorkDir {
 public:
  explicit WorkDir(std::string root);
  const std::string& root() const { return root_; }
  std::string ManifestPath() const;
  std::string ResolvedConfigPath() const;
  std::string LogPath(const std::string& stage) const;
  std::string StageDir(const std::string& stage) const;
  std::string TempStageDir(const std::string& stage) const;
  std::string Path(const std::string& relative) const;

  // Creates root/, logs/ and .tmp/; throws Error naming the folder on failure.
  void Create() const;
  // A fresh, empty .tmp/<stage>/ (a leftover from a killed run is removed).
  std::string PrepareTempStageDir(const std::string& stage) const;
  // Replaces <stage>/ by .tmp/<stage>/: the old folder is moved aside first and
  // deleted only after the new one is in place, so a crash leaves one or the
  // other, never a mix.
  void CommitStageDir(const std::string& stage) const;
  // After a kill between CommitStageDir's two renames: puts the previous
  // outputs back when the new ones never arrived, else drops the leftover.
  void RecoverInterruptedCommit(const std::string& stage) const;
  // Removes .tmp/<stage>/ (what a failed stage wrote); never throws.
  void DiscardTempStageDir(const std::string& stage) const;
  // Bytes free for an unprivileged writer on the work directory's filesystem.
  uint64_t FreeBytes() const;

 private:
  std::string root_;
};

// An exclusive lock on work/.lock for as long as it lives, so two runs never
// write one work directory at once. The kernel drops it when the process dies.
class WorkDirLock {
 public:
  // Throws Error when another process holds it.
  explicit WorkDirLock(const WorkDir& work);
  ~WorkDirLock();
  WorkDirLock(const WorkDirLock&) = delete;
  WorkDirLock& operator=(const WorkDirLock&) = delete;

 private:
  int fd_ = -1;
};

// A test hook for the fault tests (tests/e2e/run_faults_test.cpp): with
// FORESTINV_TEST_KILL_AT=<stage>:<point> in the environment the process sends
// itself SIGKILL there, to hit the narrow windows of a commit that timing
// cannot: before-commit (outputs complete in .tmp/), mid-commit (previous
// outputs moved aside, new ones not yet in place), after-commit (in place, the
// manifest not yet `ok`).
void KillPointForTests(const std::string& stage, const char* point);

// Writes `contents` to `path` through a temporary file in the same folder and
// a rename, so readers see the old or the new file, never a partial one.
void WriteFileAtomic(const std::string& path, const std::string& contents);

}  // namespace forestinv::pipeline
