#pragma once
// What a survey log holds, after decoding: LiDAR scans with per-point time,
// IMU samples in SI units, and GNSS fixes. Time is int64 nanoseconds.
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "forestinv/core/point_cloud.hpp"

namespace forestinv {

// Field names every reader uses for scans.
namespace fields {
inline constexpr const char* kIntensity = "intensity";
// Per-point time relative to Scan::stamp_ns, in nanoseconds (may be negative
// when the header stamp marks the end of the sweep).
inline constexpr const char* kTimeOffsetNs = "time_offset_ns";
inline constexpr const char* kRing = "ring";  // laser ring (Velodyne/Ouster/Hesai) or line (Livox)
inline constexpr const char* kTag = "tag";    // Livox return tag
// Per-point SemanticClass of a labelled log (the simulator's truth_labels.bag).
inline constexpr const char* kLabel = "label";
}  // namespace fields

struct Scan {
  int64_t stamp_ns = 0;  // header stamp of the message
  std::string frame_id;
  PointCloud cloud;      // points in the LiDAR frame
  bool has_point_time = false;  // whether time_offset_ns was decoded from the data
  size_t dropped_invalid = 0;   // NaN/inf points removed while decoding
};

struct ImuSample {
  int64_t stamp_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // specific force, SI (converted from g if needed)
  bool has_orientation = false;
  Eigen::Vector4d orientation_xyzw = Eigen::Vector4d(0, 0, 0, 1);
};

struct GnssFix {
  int64_t stamp_ns = 0;
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
  int status = 0;  // sensor_msgs/NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  Eigen::Vector3d position_variance_m2 = Eigen::Vector3d::Zero();  // diagonal of the covariance
};

}  // namespace forestinv
