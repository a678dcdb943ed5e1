#include "forestinv/pipeline/sensor_presets.hpp"

#include <filesystem>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::pipeline {

namespace fs = std::filesystem;

const std::vector<SensorPreset>& SensorPresets() {
  static const std::vector<SensorPreset> presets = {
      {"mid360", "livox_mid360", "mid360"},
      {"vlp16", "velodyne_vlp16", "vlp16"},
      {"os1-64", "ouster_os1", "os1-64"},
  };
  return presets;
}

std::string ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::vector<std::string> ConfigDirs() {
  std::vector<std::string> dirs;
  const std::string exe_dir = ExecutableDir();
  if (!exe_dir.empty()) dirs.push_back((fs::path(exe_dir) / ".." / "configs").lexically_normal().string());
  dirs.emplace_back(FORESTINV_CONFIGS_DIR);
  return dirs;
}

std::vector<std::string> SensorPresetOverrides(const std::string& name) {
  const SensorPreset* preset = nullptr;
  std::string known;
  for (const auto& p : SensorPresets()) {
    if (p.name == name) preset = &p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  if (preset == nullptr) throw Error("--sensor " + name + ": unknown sensor (known: " + known + ")");
  std::string path;
  for (const auto& dir : ConfigDirs()) {
    const fs::path p = fs::path(dir) / (preset->config_file + ".json");
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      path = p.string();
      break;
    }
  }
  if (path.empty()) throw Error("--sensor " + name + ": its preset " + preset->config_file + ".json is not installed");
  const nlohmann::json json = config::ReadConfigFile(path);
  std::vector<std::string> out;
  if (!json.is_object()) throw Error(path + ": a config preset must be a JSON object");
  for (const auto& [section, keys] : json.items()) {
    if (!keys.is_object()) throw Error(path + ": section " + section + " must be an object");
    for (const auto& [key, value] : keys.items()) out.push_back(section + "." + key + "=" + value.dump());
  }
  out.push_back("segment.sensor=" + preset->model);
  return out;
}

}  // namespace forestinv::pipeline
