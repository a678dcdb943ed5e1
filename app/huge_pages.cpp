#include "huge_pages.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace forestinv::app {
namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb=1";
constexpr const char* kGuard = "FORESTINV_HUGE_PAGES";

// THP in "always" or "madvise" mode: glibc's madvise(MADV_HUGEPAGE) then works.
bool TransparentHugePagesAvailable() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  return line.find("[always]") != std::string::npos || line.find("[madvise]") != std::string::npos;
}

}  // namespace

void ReexecWithHugePages(int argc, char** argv) {
  (void)argc;
  if (const char* guard = std::getenv(kGuard)) {
    (void)guard;
    return;  // already re-executed, or switched off by the user
  }
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr) return;
  if (!TransparentHugePagesAvailable()) return;
  const std::string value = tunables != nullptr && *tunables ? std::string(tunables) + ":" + kTunable : kTunable;
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0 || setenv(kGuard, "1", 1) != 0) return;
  // The executable's own path, not /proc/self/exe: the process is named
  // after the file it runs, and `top` or `ps` should show forestinv, not exe.
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return;
  execv(self.c_str(), argv);
  // execv failed: carry on with normal pages.
}

}  // namespace forestinv::app
