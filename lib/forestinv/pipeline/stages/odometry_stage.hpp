#pragma once
// odometry: the survey log → odometry/trajectory.tum (body/IMU poses at the
// end of every scan, TUM with nanosecond stamps), odometry/keyframes.tum,
// odometry/map.pcd (deskewed points placed with the estimated poses, one per
// odometry.output_voxel_m voxel, with intensity and scan_index) and
// odometry/diagnostics.csv (per scan: points, inliers, residual, degeneracy,
// iterations, time) — odometry/lidar_inertial_odometry.hpp.
#include <memory>

#include "forestinv/pipeline/stage.hpp"

namespace forestinv::pipeline {

std::unique_ptr<Stage> MakeOdometryStage();

}  // namespace forestinv::pipeline
