#pragma once
// `forestinv simulate`: a synthetic survey with complete ground truth, written
// to a folder (data/README.md documents the files):
//   survey.bag        PointCloud2 in the sensor's real driver layout + Imu
//                     (--format mcap|db3: a ROS 2 bag folder survey/ instead,
//                     survey_0.mcap or survey_0.db3 with metadata.yaml)
//   truth_labels.bag  per-point class and tree_id, aligned with each scan
//   trees.csv         the inventory truth
//   trajectory.tum    IMU-rate body poses, absolute stamps
//   dem.tif           the true terrain
//   truth_map.pcd     every simulated point in the world frame, class and tree_id
//   sim_config.json   the configuration used, seed included
// The folder is written under a temporary name and renamed when complete.
#include <cstdint>
#include <string>

#include "forestinv/config/sim_config.hpp"

namespace forestinv::pipeline {

struct SimulateResult {
  int64_t frames = 0, points = 0, imu_samples = 0, rays = 0;
  int trees = 0;
  double survey_duration_s = 0;
  double elapsed_s = 0;
  double RaysPerSecond() const { return elapsed_s > 0 ? rays / elapsed_s : 0; }
};

// Topics written, by sensor model (the real drivers' defaults).
struct SimTopics {
  std::string lidar, imu, labels;
  std::string gnss = "/gnss/fix";  // written when gnss.enabled
};
SimTopics TopicsForSensor(const std::string& model);

// How the survey log is written: a ROS 1 bag (survey.bag), or a ROS 2 bag
// folder (survey/) with MCAP (zstd chunks) or sqlite3 storage. The messages
// are the same in each; the truth labels stay a ROS 1 bag.
enum class SurveyFormat { kRos1Bag, kMcap, kDb3 };
// "bag", "mcap" or "db3"; throws Error naming the choices.
SurveyFormat ParseSurveyFormat(const std::string& name);
// The survey log's name inside the output folder: "survey.bag" or "survey".
std::string SurveyLogName(SurveyFormat format);

// Throws Error when out_dir exists (unless overwrite) or on any failure; a
// failed run leaves no out_dir behind.
SimulateResult Simulate(const config::SimConfig& config, const std::string& out_dir, bool overwrite,
                        SurveyFormat format = SurveyFormat::kRos1Bag);

// Finds a scenario preset by name (configs/sim/NAME.json next to the binary's
// source tree) or takes `name_or_path` as a file; throws Error listing the
// presets when there is none of that name.
std::string FindSimPreset(const std::string& name_or_path);

}  // namespace forestinv::pipeline
