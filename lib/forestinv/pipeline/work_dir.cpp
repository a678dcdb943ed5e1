#include "forestinv/pipeline/work_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"

namespace fs = std::filesystem;

namespace forestinv::pipeline {
namespace {

void CreateDirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw Error(p.string() + ": cannot create folder (" + ec.message() + ")");
}

void FsyncPath(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

WorkDir::WorkDir(std::string root) : root_(std::move(root)) {}

std::string WorkDir::ManifestPath() const { return Path("manifest.json"); }
std::string WorkDir::ResolvedConfigPath() const { return Path("config.resolved.json"); }
std::string WorkDir::LogPath(const std::string& stage) const { return Path("logs/" + stage + ".log"); }
std::string WorkDir::StageDir(const std::string& stage) const { return Path(stage); }
std::string WorkDir::TempStageDir(const std::string& stage) const { return Path(".tmp/" + stage); }
std::string WorkDir::Path(const std::string& relative) const { return (fs::path(root_) / relative).string(); }

void WorkDir::Create() const {
  CreateDirs(root_);
  CreateDirs(Path("logs"));
  CreateDirs(Path(".tmp"));
}

std::string WorkDir::PrepareTempStageDir(const std::string& stage) const {
  const fs::path tmp = TempStageDir(stage);
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (ec) throw Error(tmp.string() + ": cannot remove leftover folder (" + ec.message() + ")");
  CreateDirs(tmp);
  return tmp.string();
}

void WorkDir::CommitStageDir(const std::string& stage) const {
  const fs::path tmp = TempStageDir(stage);
  const fs::path dst = StageDir(stage);
  const fs::path old = Path(".tmp/" + stage + ".old");
  std::error_code ec;
  fs::remove_all(old, ec);
  if (fs::exists(dst)) {
    fs::rename(dst, old, ec);
    if (ec) throw Error(dst.string() + ": cannot move previous outputs aside (" + ec.message() + ")");
  }
  fs::rename(tmp, dst, ec);
  if (ec) {
    std::error_code ignored;
    if (fs::exists(old)) fs::rename(old, dst, ignored);  // put the previous outputs back
    throw Error(dst.string() + ": cannot move new outputs into place (" + ec.message() + ")");
  }
  FsyncPath(root_);
  fs::remove_all(old, ec);
}

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(tmp + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw Error(tmp + ": write failed (disk full?)");
  }
  FsyncPath(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw Error(path + ": cannot replace with " + tmp);
  }
}

}  // namespace forestinv::pipeline
