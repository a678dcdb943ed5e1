#pragma once
// Shared helpers for the test suite: the shared real-data folder (skip when
// absent), scratch directories, and running the real forestinv binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

namespace forestinv::testing {

// ../shared/data, or "" when it is absent.
std::string SharedDataDir();

// Skips the current test with a message when ../shared/data/<relative> is absent.
#define FORESTINV_REQUIRE_SHARED(relative, out_path)                                 \
  do {                                                                               \
    out_path = ::forestinv::testing::SharedDataPath(relative);                       \
    if (out_path.empty()) GTEST_SKIP() << "shared data absent: " << (relative);      \
  } while (0)
std::string SharedDataPath(const std::string& relative);

// A fresh empty directory under the system temp dir, removed by the destructor.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs a shell command line and captures its output.
CommandResult RunCommand(const std::string& command_line);
// Runs the built forestinv binary with `arguments` (already shell-quoted).
CommandResult RunForestinv(const std::string& arguments);

// The message of the forestinv::Error `f` throws, or "" when it does not throw.
std::string ErrorOf(const std::function<void()>& f);

std::string ReadFile(const std::string& path);
void WriteFile(const std::string& path, const std::string& contents);

}  // namespace forestinv::testing
