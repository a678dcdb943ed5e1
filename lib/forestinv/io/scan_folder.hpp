#pragma once
// A survey log that is a folder of scans: KITTI .bin files (float32 x, y, z,
// intensity), .pcd or .ply files, one kind per folder, taken in name order,
// with their stamps and an optional IMU stream:
//
//   folder/                      (or folder/velodyne/ holding the scans, KITTI style)
//     000000.bin 000001.bin ...
//     times.txt | timestamps.txt one stamp per line in scan order, or "name stamp"
//                                per line; stamps in seconds ("0.103", "1.03e-01"),
//                                or nanoseconds when an integer above 1e12
//     imu.csv                    optional: header stamp_ns|stamp_s,gx,gy,gz,ax,ay,az
//                                [,qx,qy,qz,qw]; rad/s and m/s² (input.imu_accel_unit
//                                tells or detects g)
//
// Without a stamps file the names must be stamps themselves (seconds with a
// decimal point, "1650000000.100.pcd", or nanoseconds of 16+ digits), so that
// KITTI's "000001" is never taken for 1 s.
#include <memory>
#include <string>

#include "forestinv/config/input_options.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace forestinv::io {

// True for a directory holding .bin, .pcd or .ply files (directly or in velodyne/).
bool IsScanFolder(const std::string& path);

// Messages come in time order, IMU before a scan with the same stamp. Per-point
// time in PCD/PLY scans becomes fields::kTimeOffsetNs: "time" (float seconds,
// relative), "t" (uint32 ns, relative), "timestamp" (absolute, ns or s by
// magnitude), or "time_offset_ns" as forestinv writes it; input.point_time
// can force one of them or "none". Throws Error naming the folder or file when
// the layout is unusable (no scans, mixed kinds, stamps missing or unparsable);
// Next() throws naming the file and line for stamps going backwards, IMU gaps
// over input.max_imu_gap_s, and scans with no valid point (unless
// input.skip_empty_scans).
std::unique_ptr<SurveyReader> OpenScanFolder(const std::string& path, const config::InputOptions& options);

}  // namespace forestinv::io
