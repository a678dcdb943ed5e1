#include "forestinv/pipeline/work_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  KillPointForTests(stage, "mid-commit");
  fs::rename(tmp, dst, ec);
  if (ec) {
    std::error_code ignored;
    if (fs::exists(old)) fs::rename(old, dst, ignored);  // put the previous outputs back
    throw Error(dst.string() + ": cannot move new outputs into place (" + ec.message() + ")");
  }
  FsyncPath(root_);
  fs::remove_all(old, ec);
}

void WorkDir::RecoverInterruptedCommit(const std::string& stage) const {
  const fs::path old = Path(".tmp/" + stage + ".old");
  std::error_code ec;
  if (!fs::exists(old, ec)) return;
  if (!fs::exists(StageDir(stage), ec)) {
    fs::rename(old, StageDir(stage), ec);
    if (ec) throw Error(old.string() + ": cannot restore the previous outputs (" + ec.message() + ")");
  } else {
    fs::remove_all(old, ec);
  }
}

void WorkDir::DiscardTempStageDir(const std::string& stage) const {
  std::error_code ec;
  fs::remove_all(TempStageDir(stage), ec);
}

uint64_t WorkDir::FreeBytes() const {
  struct statvfs st {};
  if (::statvfs(root_.c_str(), &st) != 0) return UINT64_MAX;  // unknown: do not block on it
  return static_cast<uint64_t>(st.f_bavail) * st.f_frsize;
}

WorkDirLock::WorkDirLock(const WorkDir& work) {
  const std::string path = work.Path(".lock");
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path + ": cannot open (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw Error(work.root() + ": another forestinv run is using this work directory");
  }
}

WorkDirLock::~WorkDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

void KillPointForTests(const std::string& stage, const char* point) {
  static const char* const kill_at = std::getenv("FORESTINV_TEST_KILL_AT");
  if (kill_at != nullptr && stage + ":" + point == kill_at) std::raise(SIGKILL);
}

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  const auto fail = [&](const std::string& what) {
    const std::string reason = errno != 0 ? std::strerror(errno) : "I/O error";
    std::error_code ec;
    fs::remove(tmp, ec);  // a partial temporary file only takes room
    throw Error(what + " (" + reason + ")");
  };
  {
    errno = 0;
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(tmp + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) fail(tmp + ": write failed");
  }
  FsyncPath(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path + ": cannot replace with " + tmp);
}

}  // namespace forestinv::pipeline
