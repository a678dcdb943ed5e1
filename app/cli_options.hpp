#pragma once
// Options shared by `run` and the stage subcommands, and their translation to
// a resolved Config. CLI11 wiring only: the work happens in the library.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "forestinv/config/config.hpp"

namespace forestinv::app {

struct CommonOptions {
  std::string work_dir;
  std::string config_path;
  std::vector<std::string> overrides;  // --set section.key=value
  int threads = -1;                    // -1: keep general.threads
  std::string lidar_topic, imu_topic;
  std::string sensor;  // --sensor: configs/ preset of a sensor + its model
  bool allow_truncated = false;
  bool print_config = false;
};

// Adds --work, --config, --set, --sensor, --threads, --lidar-topic, --imu-topic,
// --allow-truncated and --print-config to `command`.
void AddCommonOptions(CLI::App* command, CommonOptions* options, bool work_required);

// defaults < --sensor < --config < --set < dedicated flags (--threads, --lidar-topic, ...).
config::Config ResolveCommonConfig(const CommonOptions& options);

// The help text listing every config key (for --help epilogues).
std::string ConfigKeysHelp();

}  // namespace forestinv::app
