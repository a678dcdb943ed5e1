#pragma once
// Configuration of `forestinv simulate`: a scenario preset (configs/sim/*.json)
// plus --set overrides, resolved strictly like the pipeline's Config.
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/sim_platform_options.hpp"
#include "forestinv/config/sim_scene_options.hpp"
#include "forestinv/config/sim_sensor_options.hpp"

namespace forestinv::config {

struct SimRunOptions {
  uint64_t seed = 1;           // every random choice of the scene, sensor and IMU
  int threads = 0;             // 0 = all cores; outputs do not depend on it
  int64_t start_stamp_ns = 1700000000000000000;  // absolute time of the first IMU sample
  bool write_truth_map = true;  // truth_map.pcd: every simulated point with class and tree_id

  template <class V>
  void Visit(V& v) {
    v("seed", seed, "seed for every random choice");
    v("threads", threads, "worker threads; 0 = all cores (outputs do not depend on it)");
    v("start_stamp_ns", start_stamp_ns, "absolute time of the survey start (ns since the epoch)");
    v("write_truth_map", write_truth_map, "write truth_map.pcd with every simulated point");
  }
  bool Check(std::string* why) const {
    if (threads < 0) {
      *why = "threads: must be >= 0";
      return false;
    }
    if (start_stamp_ns <= 0) {
      *why = "start_stamp_ns: must be > 0";
      return false;
    }
    return true;
  }
};

struct SimConfig {
  SimRunOptions run;
  SceneOptions scene;
  SensorOptions sensor;
  PlatformOptions platform;
  ImuSimOptions imu;
  GnssSimOptions gnss;

  template <class V>
  void VisitSections(V&& v) {
    v("run", run);
    v("scene", scene);
    v("sensor", sensor);
    v("platform", platform);
    v("imu", imu);
    v("gnss", gnss);
  }
};

}  // namespace forestinv::config
