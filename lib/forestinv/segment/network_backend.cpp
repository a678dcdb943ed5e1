#include "forestinv/segment/network_backend.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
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

const NetworkBackend* Load() {
  using Entry = const NetworkBackend* (*)(int);
  std::string looked;
  for (const fs::path& dir : PluginDirs()) {
    const fs::path file = dir / kNetworkPluginFile;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      looked += (looked.empty() ? "" : ", ") + dir.string();
      continue;
    }
    // RTLD_LOCAL: torch's symbols stay out of the global namespace; the plugin
    // is never unloaded (its static objects live until exit).
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (handle == nullptr) {
      const char* why = dlerror();
      throw Error(file.string() + ": cannot load the range-image network plugin: " + (why ? why : "unknown reason"));
    }
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, kNetworkBackendEntry));
    if (entry == nullptr) throw Error(file.string() + ": not a forestinv network plugin (no entry point)");
    const NetworkBackend* backend = entry(kNetworkBackendAbi);
    if (backend == nullptr) {
      throw Error(file.string() + ": network plugin from another forestinv build (interface version mismatch); "
                  "rebuild or reinstall forestinv");
    }
    return backend;
  }
  throw Error(std::string("the range-image network needs ") + kNetworkPluginFile +
              " (built with forestinv) and it is not in: " + looked + " (set FORESTINV_PLUGIN_DIR to its folder)");
}

}  // namespace

const NetworkBackend& TorchBackend() {
  // Not a function-local static: a failed load must throw every time, not once.
  static std::mutex mutex;
  static const NetworkBackend* backend = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (backend == nullptr) backend = Load();
  return *backend;
}

// range_model.hpp's file functions live in the plugin: the archive is libtorch's.
RangeModelMeta ReadRangeModelMeta(const std::string& path) { return TorchBackend().ReadMeta(path); }

void WriteInitialModel(const std::string& path, const RangeModelMeta& meta, uint64_t seed) {
  TorchBackend().WriteInitialModel(path, meta, seed);
}

}  // namespace forestinv::segment
