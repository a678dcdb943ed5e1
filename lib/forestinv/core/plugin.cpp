#include "forestinv/core/plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> PluginDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("FORESTINV_PLUGIN_DIR"); env != nullptr && *env != '\0') dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path());
    dirs.push_back(exe.parent_path().parent_path() / "lib" / "forestinv");
  }
#ifdef FORESTINV_PLUGIN_BUILD_DIR
  dirs.emplace_back(FORESTINV_PLUGIN_BUILD_DIR);
#endif
  return dirs;
}

}  // namespace

std::string PluginSearchPath() {
  std::string path;
  for (const fs::path& dir : PluginDirs()) path += (path.empty() ? "" : ", ") + dir.string();
  return path;
}

const void* LoadPlugin(const std::string& file, const std::string& entry, int abi, const std::string& role) {
  using Entry = const void* (*)(int);
  for (const fs::path& dir : PluginDirs()) {
    const fs::path path = dir / file;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) continue;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (handle == nullptr) {
      const char* why = dlerror();
      throw Error(path.string() + ": cannot load the plugin for " + role + ": " + (why ? why : "unknown reason"));
    }
    const auto function = reinterpret_cast<Entry>(dlsym(handle, entry.c_str()));
    if (function == nullptr) throw Error(path.string() + ": not a forestinv plugin (no " + entry + ")");
    const void* backend = function(abi);
    if (backend == nullptr) {
      throw Error(path.string() + ": plugin from another forestinv build (interface version mismatch); "
                  "rebuild or reinstall forestinv");
    }
    return backend;
  }
  throw Error(role + " needs " + file + " (built with forestinv) and it is not in: " + PluginSearchPath() +
              " (set FORESTINV_PLUGIN_DIR to its folder)");
}

}  // namespace forestinv
