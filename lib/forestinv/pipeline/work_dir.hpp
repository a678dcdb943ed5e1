#pragma once
// Layout of a work directory and the atomic file operations its commits use.
//
//   work/manifest.json  config.resolved.json  logs/<stage>.log
//   work/<stage>/...    outputs of each stage
//   work/.tmp/<stage>/  where a running stage writes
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

 private:
  std::string root_;
};

// Writes `contents` to `path` through a temporary file in the same folder and
// a rename, so readers see the old or the new file, never a partial one.
void WriteFileAtomic(const std::string& path, const std::string& contents);

}  // namespace forestinv::pipeline
