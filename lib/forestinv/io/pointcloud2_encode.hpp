#pragma once
// Encoding of one LiDAR sweep into a sensor_msgs/PointCloud2 body laid out
// byte for byte like a real driver publishes it, without ROS types. The
// simulator writes its bags with these layouts so that every reader (ours,
// FAST-LIO, LIO-SAM, rviz) meets the same fields, types, offsets and padding
// as on a real survey. The decoder side is pointcloud2_decode.hpp.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::io {

// The published layout of one driver (all little-endian on a little-endian host):
enum class DriverLayout {
  // livox_ros_driver2, xfer_format 0 (LivoxPointXyzrtlt, packed, point_step 26):
  // x 0, y 4, z 8, intensity 12 float32; tag 16, line 17 uint8; timestamp 18
  // float64, absolute nanoseconds on the header stamp's clock.
  kLivoxRos2Driver,
  // velodyne_pointcloud PointcloudXYZIRT (PointCloud2Modifier, packed,
  // point_step 22): x 0, y 4, z 8, intensity 12 float32; ring 16 uint16;
  // time 18 float32, seconds after the header stamp.
  kVelodyne,
  // ouster-ros ouster_ros::Point (PCL, EIGEN_ALIGN16, point_step 48): x 0, y 4,
  // z 8, intensity 16 float32; t 20 uint32 ns after the header stamp;
  // reflectivity 24, ring 26, ambient 28 uint16; range 32 uint32 mm.
  kOuster,
  // HesaiLidar_General_ROS PointXYZIT (PCL, EIGEN_ALIGN16, point_step 48): x 0,
  // y 4, z 8, intensity 16 float32; timestamp 24 float64, absolute seconds;
  // ring 32 uint16.
  kHesai,
};

// "livox", "velodyne", "ouster" or "hesai": the names the decoder reports as
// its per-point time convention and input.point_time accepts.
const char* DriverLayoutName(DriverLayout layout);
// The inverse of DriverLayoutName; throws Error naming `name` and the choices.
DriverLayout ParseDriverLayout(const std::string& name);

// One sweep, sensor-independent. Optional per-point vectors are either empty
// (stored as 0) or hold one value per point.
struct ScanPoints {
  int64_t stamp_ns = 0;  // header stamp: the start of the sweep
  std::string frame_id;
  std::vector<Eigen::Vector3f> xyz_m;   // in the LiDAR frame; NaN marks no return
  std::vector<float> intensity;         // optional
  std::vector<int64_t> time_offset_ns;  // optional; after stamp_ns, >= 0
  std::vector<uint16_t> ring;           // optional; Livox stores it as uint8 `line`
  std::vector<uint8_t> tag;             // optional; only Livox has a field for it
};

// Per-point truth aligned point for point with a ScanPoints (same order).
struct LabelPoints {
  int64_t stamp_ns = 0;
  std::string frame_id;
  std::vector<Eigen::Vector3f> xyz_m;
  std::vector<uint8_t> label;    // SemanticClass, one per point
  std::vector<int32_t> tree_id;  // one per point; -1 for no tree
};

// A PointCloud2 body that owns its bytes.
struct EncodedCloud {
  RawPointCloud2 layout;      // height 1; data/data_size unset (see View)
  std::vector<uint8_t> data;  // height * row_step bytes, padding zeroed
  bool is_dense = true;       // no NaN/inf coordinates
  // The layout pointing into `data`; valid while this object is unchanged.
  RawPointCloud2 View() const;
};

// Encodes `scan` in `layout`. How exactly per-point time is stored depends on
// the layout: Ouster keeps whole nanoseconds; Velodyne's float32 seconds round
// to 6e-8 of the offset; Livox's and Hesai's float64 absolute times round to
// half an ulp of the absolute value (128 ns for Livox nanoseconds in
// 2006-2043, 119 ns for Hesai seconds in 2004-2038). Throws Error when a
// vector's length differs from xyz_m's, an offset is negative or beyond 10 s
// (Ouster's uint32 ns: 4.29 s), or a ring does not fit Livox's uint8 `line`.
EncodedCloud EncodeScan(const ScanPoints& scan, DriverLayout layout);

// The simulator's truth cloud: x 0, y 4, z 8 float32; label 12 uint8;
// tree_id 16 int32 (aligned); point_step 20. Throws Error when label or
// tree_id does not hold one value per point.
EncodedCloud EncodeLabels(const LabelPoints& labels);

}  // namespace forestinv::io
