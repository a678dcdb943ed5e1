#pragma once
// `--sensor NAME`: the config preset of a sensor and its usual ROS driver
// (configs/<file>.json: topics, per-point time convention, IMU units, the
// LiDAR–IMU extrinsic), plus the shipped segmentation model for it.
#include <string>
#include <vector>

namespace forestinv::pipeline {

struct SensorPreset {
  std::string name;         // --sensor value
  std::string config_file;  // configs/<config_file>.json
  std::string model;        // segment.sensor: models/<model>.pt
};

const std::vector<SensorPreset>& SensorPresets();

// "section.key=value" assignments (values as JSON) of the preset's config file
// followed by segment.sensor. Throws Error listing the known names for an
// unknown one, or naming the preset file when it is missing or bad.
std::vector<std::string> SensorPresetOverrides(const std::string& name);

// The folder of the running executable ("" when /proc/self/exe is unreadable).
std::string ExecutableDir();

// Where shipped configs are looked up: <exe>/../configs, then the source tree's.
std::vector<std::string> ConfigDirs();

}  // namespace forestinv::pipeline
