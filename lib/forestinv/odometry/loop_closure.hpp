#pragma once
// Loop closure over the keyframes of a finished front-end run. A keyframe is
// a candidate of the nearest earlier keyframe within loop_search_radius_m (in
// the odometry frame, where drift is still small) taken at least
// loop_min_time_gap_s before it. The candidate is verified by registering the
// keyframe's cloud (its scans and loop_source_keyframes neighbours each side)
// against the submap around the earlier keyframe (loop_target_keyframes each
// side), from the odometry's relative pose, and accepted only when the fit is
// good (inlier fraction, RMS), the geometry pins every translation direction
// (a featureless or one-sided match is ambiguous) and the correction is small
// enough to be drift rather than a similar-looking place.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/odometry/keyframe_clouds.hpp"
#include "forestinv/odometry/point_to_plane_icp.hpp"

namespace forestinv::odometry {

struct LoopClosure {
  size_t earlier = 0, later = 0;  // keyframe indices
  // Measured pose of the later keyframe in the earlier one's frame.
  Eigen::Isometry3d earlier_from_later = Eigen::Isometry3d::Identity();
  double guess_distance_m = 0;  // between the two in the odometry frame
  double correction_m = 0;      // how far registration moved the odometry's relative pose
  PointToPlaneResult registration;
  bool accepted = false;
  std::string verdict;  // "accepted" or why not
};

// Every candidate, verified (accepted or not), in keyframe order. Candidates
// are registered in parallel; each result depends only on its inputs.
std::vector<LoopClosure> FindLoopClosures(const KeyframeClouds& keyframes,
                                          const config::OdometryOptions& options);

}  // namespace forestinv::odometry
