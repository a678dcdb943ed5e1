#include "cli_options.hpp"

#include <sstream>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/pipeline/sensor_presets.hpp"

namespace forestinv::app {

void AddCommonOptions(CLI::App* command, CommonOptions* options, bool work_required) {
  auto* work = command->add_option("-w,--work", options->work_dir,
                                   "Work directory: stage outputs, manifest.json, logs/");
  if (work_required) work->required();
  command->add_option("-c,--config", options->config_path,
                      "JSON file of config overrides (see configs/ for presets)")
      ->check(CLI::ExistingFile);
  command->add_option("-s,--set", options->overrides,
                      "Override one config key: section.key=value (repeatable)")
      ->type_name("KEY=VALUE");
  std::string sensors;
  for (const auto& p : pipeline::SensorPresets()) sensors += (sensors.empty() ? "" : "|") + p.name;
  command->add_option("--sensor", options->sensor,
                      "Sensor preset (" + sensors + "): its driver's topics, time convention, IMU units and "
                      "LiDAR-IMU extrinsic from configs/, and its segmentation model");
  command->add_option("-j,--threads", options->threads,
                      "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--lidar-topic", options->lidar_topic,
                      "PointCloud2 topic (same as --set input.lidar_topic=...)");
  command->add_option("--imu-topic", options->imu_topic,
                      "Imu topic, or \"none\" for LiDAR-only (same as --set input.imu_topic=...)");
  command->add_flag("--allow-truncated", options->allow_truncated,
                    "Process the readable part of a truncated log");
  command->add_flag("--print-config", options->print_config,
                    "Print the resolved configuration (every key) as JSON and exit");
}

config::Config ResolveCommonConfig(const CommonOptions& options) {
  std::vector<std::string> overrides;
  std::string config_path = options.config_path;
  if (!options.sensor.empty()) {
    // The preset goes first, then the --config file's keys, so both can change it.
    overrides = pipeline::SensorPresetOverrides(options.sensor);
    if (!config_path.empty()) {
      const nlohmann::json file = config::ReadConfigFile(config_path);
      if (!file.is_object()) throw Error(config_path + ": a config file must be a JSON object");
      for (const auto& [section, keys] : file.items()) {
        if (!keys.is_object()) throw Error(config_path + ": section " + section + " must be an object");
        for (const auto& [key, value] : keys.items()) overrides.push_back(section + "." + key + "=" + value.dump());
      }
      config_path.clear();
    }
  }
  overrides.insert(overrides.end(), options.overrides.begin(), options.overrides.end());
  if (options.threads >= 0) overrides.push_back("general.threads=" + std::to_string(options.threads));
  if (!options.lidar_topic.empty()) overrides.push_back("input.lidar_topic=" + options.lidar_topic);
  if (!options.imu_topic.empty()) overrides.push_back("input.imu_topic=" + options.imu_topic);
  if (options.allow_truncated) overrides.push_back("input.allow_truncated=true");
  return config::ResolveConfig(config_path, overrides);
}

std::string ConfigKeysHelp() {
  std::ostringstream out;
  out << "Config keys (--set KEY=VALUE; defaults via --print-config):\n";
  for (const auto& [key, help] : config::ConfigKeyHelp()) {
    out << "  " << key << std::string(key.size() < 34 ? 34 - key.size() : 1, ' ') << help << "\n";
  }
  return out.str();
}

}  // namespace forestinv::app
