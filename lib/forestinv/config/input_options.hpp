#pragma once
// How survey logs are read: topic choice, sensor conventions, extrinsics and
// the checks applied to the stream (config section "input").
#include <array>
#include <string>

namespace forestinv::config {

struct InputOptions {
  // PointCloud2 topic; empty picks the only one (an error when there are several);
  // "none" reads only IMU and GNSS.
  std::string lidar_topic;
  // sensor_msgs/Imu topic; empty picks the only one; "none" runs LiDAR-only.
  std::string imu_topic;
  // sensor_msgs/NavSatFix topic; empty picks the only one; "none" ignores GNSS.
  std::string gnss_topic;
  // Per-point time convention: "auto" (detect from field names and values), "none"
  // (ignore per-point time), or one of "velodyne", "ouster", "livox", "hesai".
  std::string point_time = "auto";
  // IMU acceleration unit: "auto" (from the gravity magnitude at rest), "g" or "m/s2".
  std::string imu_accel_unit = "auto";
  // Pose of the LiDAR in the IMU frame, imu_from_lidar: translation (m) then
  // quaternion x, y, z, w. A point p_lidar maps to imu_from_lidar * p_lidar.
  std::array<double, 7> imu_from_lidar_xyz_qxyzw{0, 0, 0, 0, 0, 0, 1};
  // Added to LiDAR stamps to put them on the IMU clock: t_imu = t_lidar + offset.
  double lidar_time_offset_s = 0.0;
  // A gap between consecutive IMU samples longer than this is an error.
  double max_imu_gap_s = 0.5;
  // Points closer than this to the sensor (platform, operator) are dropped while decoding.
  double min_range_m = 0.3;
  // Read what is readable of a truncated log instead of failing.
  bool allow_truncated = false;
  // Skip (and count) scans with no valid points instead of failing.
  bool skip_empty_scans = false;
  // A scan of more points is refused before it is decoded (a whole map on the
  // LiDAR topic, a damaged width): it bounds the memory one scan takes. The
  // densest spinning LiDARs give under 0.7 million points a sweep.
  int max_points_per_scan = 4'000'000;
  // An IMU slower than this is an error: the odometry integrates it between
  // and within scans, and at 10 Hz it cannot follow a walking platform's
  // turns (survey IMUs give 100-400 Hz). 0 turns the check off.
  double min_imu_rate_hz = 25;

  template <class V>
  void Visit(V& v) {
    v("lidar_topic", lidar_topic, "PointCloud2 topic; empty picks the only one; \"none\" reads IMU/GNSS only");
    v("imu_topic", imu_topic, "Imu topic; empty picks the only one; \"none\" runs LiDAR-only");
    v("gnss_topic", gnss_topic, "NavSatFix topic; empty picks the only one; \"none\" ignores GNSS");
    v("point_time", point_time, "per-point time convention: auto|none|velodyne|ouster|livox|hesai");
    v("imu_accel_unit", imu_accel_unit, "IMU acceleration unit: auto|g|m/s2");
    v("imu_from_lidar_xyz_qxyzw", imu_from_lidar_xyz_qxyzw,
      "LiDAR pose in the IMU frame: x y z (m), qx qy qz qw");
    v("lidar_time_offset_s", lidar_time_offset_s, "t_imu = t_lidar + offset (s)");
    v("max_imu_gap_s", max_imu_gap_s, "longest tolerated gap between IMU samples (s)");
    v("min_range_m", min_range_m, "drop points closer than this to the sensor (m)");
    v("allow_truncated", allow_truncated, "process the readable part of a truncated log");
    v("skip_empty_scans", skip_empty_scans, "skip scans with no valid points instead of failing");
    v("max_points_per_scan", max_points_per_scan, "refuse scans with more points than this (bounds memory)");
    v("min_imu_rate_hz", min_imu_rate_hz, "an IMU slower than this is an error (Hz; 0: no check)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
