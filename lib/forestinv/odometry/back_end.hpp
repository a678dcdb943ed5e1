#pragma once
// The batch back-end after the front-end has seen the whole log: loop
// closure, the keyframe pose graph, and the correction of every scan pose and
// of the map. Offline, it runs once over all keyframes, so the result does
// not depend on when a loop was noticed.
//
// Corrections: each keyframe k moves by C_k = T_k^opt · (T_k^odo)⁻¹ (a
// world-frame correction); a scan between keyframes k and k+1 takes C
// interpolated in time between C_k and C_{k+1} (linear in translation, slerp
// in rotation), so its corrected pose is C · T^odo. A map point keeps its
// place in its scan's body frame (deskewed) and moves with its scan's
// correction. The moved map is not voxelised again: the corrections differ
// from scan to scan by millimetres, which would push a voxel's point into
// its neighbour's and thin the map (13 % of the points on the demo survey,
// and thin stems with them), while the duplicates it would remove are the
// few centimetres of drift apart that the front-end's voxels already merge.
#include <Eigen/Geometry>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/odometry/loop_closure.hpp"
#include "forestinv/odometry/pose_graph.hpp"

namespace forestinv::odometry {

struct BackEndResult {
  std::vector<LoopClosure> loops;  // every candidate verified
  size_t loops_closed = 0;         // accepted and kept in the graph
  PoseGraphResult graph;           // empty poses when the graph was not solved
  double max_correction_m = 0;     // largest keyframe position change
  bool gnss_in_graph = false;      // the fixes constrained the keyframes
  GnssAlignment georeference;      // enu_from_map for the final keyframes (valid with GNSS)
};

// The pose graph over `keyframes` (odometry edges between consecutive ones,
// accepted loops, gravity factors, and GNSS fixes with gnss_in_graph) solved;
// `keyframe_poses` replaced by the optimised ones. Nothing changes when no
// loop is accepted and no fix is in the graph. With `gnss` observations (and
// odometry.gnss), the final keyframes are aligned to them: the georeference.
// gravity: add the roll/pitch factors (not LiDAR-only, where the frame is not
// levelled); it also makes the GNSS alignment yaw-only.
BackEndResult OptimiseKeyframes(const KeyframeClouds& keyframes, const config::OdometryOptions& options,
                                bool gravity, std::vector<Eigen::Isometry3d>* keyframe_poses,
                                const std::vector<GnssObservation>* gnss = nullptr);

// Applies the keyframe corrections (odometry → optimised poses, both sorted
// by stamp) to every pose of `trajectory`, interpolated in time, and to every
// map point by its "scan_index" (an index into `trajectory`); the map keeps
// its points, order and fields.
void CorrectTrajectoryAndMap(const std::vector<int64_t>& keyframe_stamps_ns,
                             const std::vector<Eigen::Isometry3d>& keyframes_odometry,
                             const std::vector<Eigen::Isometry3d>& keyframes_optimised,
                             std::vector<io::StampedPose>* trajectory, PointCloud* map);

}  // namespace forestinv::odometry
