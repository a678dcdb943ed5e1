#pragma once
// The simulated LiDAR (simulate config section "sensor").
#include <array>
#include <string>

namespace forestinv::config {

struct SensorOptions {
  // mid360 (Livox, non-repetitive, 4 lines, livox_ros_driver2 fields),
  // vlp16 (Velodyne VLP-16), os1-64 (Ouster OS1-64).
  std::string model = "mid360";
  double frame_rate_hz = 10.0;
  // Points per second; 0 takes the model's datasheet rate (MID360 200k, VLP-16
  // ~300k single return, OS1-64 at 1024×10: ~655k).
  double points_per_second = 0.0;
  double min_range_m = 0.1;
  double max_range_m = 70.0;
  double range_noise_m = 0.01;        // 1-sigma range error
  double dropout_probability = 0.02;  // rays lost for no geometric reason
  // Beam footprint: rays whose footprint straddles an edge return a mix of the
  // near and far surface (the "ghost" points between a stem and background).
  double beam_divergence_mrad = 2.0;
  // Pose of the LiDAR in the IMU (body) frame: x y z (m), qx qy qz qw.
  std::array<double, 7> imu_from_lidar_xyz_qxyzw{0, 0, 0.1, 0, 0, 0, 1};
  // LiDAR clock = IMU clock - offset: stamps written are shifted by this (s).
  double lidar_time_offset_s = 0.0;

  template <class V>
  void Visit(V& v) {
    v("model", model, "LiDAR model: mid360 | vlp16 | os1-64");
    v("frame_rate_hz", frame_rate_hz, "frames (scans) per second");
    v("points_per_second", points_per_second, "points per second; 0 = the model's datasheet rate");
    v("min_range_m", min_range_m, "minimum range (m)");
    v("max_range_m", max_range_m, "maximum range (m)");
    v("range_noise_m", range_noise_m, "1-sigma range noise (m)");
    v("dropout_probability", dropout_probability, "probability a ray returns nothing");
    v("beam_divergence_mrad", beam_divergence_mrad, "beam divergence (mrad), for mixed edge returns");
    v("imu_from_lidar_xyz_qxyzw", imu_from_lidar_xyz_qxyzw, "LiDAR pose in the IMU frame: x y z (m), qx qy qz qw");
    v("lidar_time_offset_s", lidar_time_offset_s, "LiDAR clock lag behind the IMU clock (s)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
