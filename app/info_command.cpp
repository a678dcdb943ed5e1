#include <iostream>

#include "commands.hpp"
#include "forestinv/config/config.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/log_summary.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::app {
namespace {

struct InfoOptions {
  std::string path;
  std::string lidar_topic, imu_topic;
  bool json = false;
};

int RunInfo(const InfoOptions& o) {
  if (io::IsPointCloudFile(o.path)) {
    const PointCloud cloud = io::ReadPointCloud(o.path);
    if (o.json) {
      std::cout << io::CloudSummaryToJson(o.path, cloud).dump(2) << "\n";
    } else {
      std::cout << io::FormatCloudSummary(o.path, cloud);
    }
    return 0;
  }
  config::InputOptions input;
  input.lidar_topic = o.lidar_topic;
  input.imu_topic = o.imu_topic;
  const auto reader = io::OpenSurvey(o.path, input);
  if (o.json) {
    std::cout << io::LogSummaryToJson(reader->Summary()).dump(2) << "\n";
  } else {
    std::cout << io::FormatLogSummary(reader->Summary());
  }
  return 0;
}

}  // namespace

void AddInfoCommand(CLI::App* app, int* exit_code) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app->add_subcommand(
      "info", "Show what a survey log or point-cloud map holds: topics, rates, point fields, "
              "time convention, IMU units, and the topics `run` would use");
  cmd->add_option("LOG", options->path, "ROS1 bag, scan folder, or LAS/PCD/PLY map")->required();
  cmd->add_option("--lidar-topic", options->lidar_topic, "PointCloud2 topic to describe");
  cmd->add_option("--imu-topic", options->imu_topic, "Imu topic to describe");
  cmd->add_flag("--json", options->json, "Print JSON instead of text");
  cmd->callback([options, exit_code] { *exit_code = RunInfo(*options); });
}

}  // namespace forestinv::app
