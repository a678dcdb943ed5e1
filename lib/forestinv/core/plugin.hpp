#pragma once
// Plugins: the parts of forestinv whose libraries are costly to link, built as
// shared objects beside the executable and loaded the first time they are used.
// Every library a process links is loaded and relocated when it starts, used or
// not: libtorch costs ~1.3 s of CPU, GDAL (and OpenCV's imgcodecs through it)
// ~90 ms, PCL's io ~30 ms, which `forestinv --help`, every stage and every test
// process would pay. Each plugin exports one extern "C" entry point,
// `const void* entry(int abi)`, returning its backend (a pointer to its
// interface class), or nullptr when `abi` is not its own (a plugin left from
// another build).
#include <mutex>
#include <string>

namespace forestinv {

// Where plugins are looked for, in order: $FORESTINV_PLUGIN_DIR, the
// executable's folder, <exe>/../lib/forestinv, then the build tree this
// library was compiled in.
std::string PluginSearchPath();

// dlopen()s `file` from the first folder that has it (RTLD_LOCAL: the plugin's
// libraries stay out of the global namespace; never unloaded) and returns
// entry(abi). Throws Error naming every folder looked in when it is missing,
// dlerror()'s reason when it does not load, and a version mismatch when the
// entry returns nullptr. `role` says what the plugin is for ("GeoTIFF and
// coordinate systems (GDAL)"), for those messages.
const void* LoadPlugin(const std::string& file, const std::string& entry, int abi, const std::string& role);

// A plugin's backend, loaded on first use (thread-safe). A failed load throws
// every time it is asked for, not only the first.
template <class Backend>
class LazyPlugin {
 public:
  LazyPlugin(const char* file, const char* entry, int abi, const char* role)
      : file_(file), entry_(entry), abi_(abi), role_(role) {}

  const Backend& Get() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (backend_ == nullptr) backend_ = static_cast<const Backend*>(LoadPlugin(file_, entry_, abi_, role_));
    return *backend_;
  }

 private:
  const char* file_;
  const char* entry_;
  int abi_;
  const char* role_;
  std::mutex mutex_;
  const Backend* backend_ = nullptr;
};

// The body of a plugin's entry point: its one backend, `Impl`, seen as
// `Interface`, or nullptr when the caller was built for another `abi`:
//   extern "C" __attribute__((visibility("default"))) const void* entry(int abi) {
//     return PluginBackend<Interface, Impl>(abi, kInterfaceAbi);
//   }
template <class Interface, class Impl>
const void* PluginBackend(int abi, int own_abi) {
  if (abi != own_abi) return nullptr;
  static const Impl backend;
  return static_cast<const Interface*>(&backend);
}

}  // namespace forestinv
