#pragma once
// LiDAR-inertial odometry over a whole survey log. Front-end: IMU
// initialisation from the still start, per-IMU-sample propagation of the
// error-state filter, per-point deskew, scan-to-map registration (iterated
// ESKF, point-to-plane against the map: ikd-trees in 8 m tiles), map insertion with on-tree
// voxel downsampling. Scans are processed one by one in time order as soon as
// the IMU covers them. Back-end (back_end.hpp), once the log is read: loop
// closure, the keyframe pose graph, and every scan pose and map point
// corrected. A log without IMU runs LiDAR-only with a constant-velocity
// prediction. Deterministic: the same log gives the same output on any
// thread count.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "forestinv/config/odometry_options.hpp"
#include "forestinv/core/point_cloud.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/odometry/gnss.hpp"
#include "forestinv/odometry/imu_init.hpp"
#include "forestinv/odometry/loop_closure.hpp"
#include "forestinv/odometry/time_offset.hpp"

namespace forestinv::odometry {

// What happened to one scan, for the diagnostics CSV.
struct ScanDiagnostics {
  uint32_t scan_index = 0;  // among the scans processed
  int64_t stamp_ns = 0;     // end of the sweep: the pose's time
  size_t raw_points = 0;
  size_t registered_points = 0;  // after range cut, voxel downsampling and max_registration_points
  size_t inliers = 0;            // matched to a map plane
  double rms_residual_m = 0;
  double degeneracy = 0;  // smallest eigenvalue of the pose information (see RegistrationResult)
  int iterations = 0;
  bool converged = false;
  // Wall-clock time of its step: its preparation (beside the previous scan's
  // map updates, which are made then) and registration. Summed over a log,
  // every scan's work once.
  double time_ms = 0;
  size_t map_points = 0;    // registration map size after inserting it
  size_t output_map_voxels = 0;  // output map's voxels after adding it (before the rarely-hit ones are dropped)
};

struct Keyframe {
  uint32_t scan_index = 0;
  int64_t stamp_ns = 0;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
};

struct OdometryResult {
  ImuInit init;
  // Body (IMU) poses at the end of every processed scan, in the map frame: the
  // body frame at initialisation, levelled (z up).
  std::vector<io::StampedPose> trajectory;
  std::vector<Keyframe> keyframes;
  std::vector<ScanDiagnostics> diagnostics;
  // Deskewed points placed with the estimated poses, one per output_voxel_m
  // voxel, with "intensity" and "scan_index".
  PointCloud map;
  size_t scans_before_init = 0;  // scans skipped while the IMU initialised
  uint64_t map_budget_refused = 0;  // points kept out of a full cube of the registration map (map_cube_points)
  size_t map_rarely_hit_dropped = 0;  // output-map voxels left out (output_min_hit_fraction)
  uint64_t map_refused = 0;  // points kept out of a full cube of the output map (output_cube_points)
  // With scan labels (odometry.scan_labels): scans that had labels and those
  // that had none (registered whole), and the foliage points left out.
  size_t scans_labelled = 0, scans_unlabelled = 0;
  size_t scans_labels_transferred = 0;  // unlabelled scans that took foliage from labelled scans' voxels
  uint64_t foliage_points_not_registered = 0;
  double distance_m = 0;         // path length of the trajectory
  bool lidar_only = false;       // the log had no IMU: constant-velocity prediction

  // The back-end: the front-end's own trajectory (before loop closure), every
  // loop candidate with its verdict, how many closed, and the largest
  // keyframe correction.
  std::vector<io::StampedPose> front_end_trajectory;
  std::vector<LoopClosure> loops;
  size_t loops_closed = 0;
  double max_loop_correction_m = 0;
  // The keyframes' clouds as stored for loop closure (KeyframeClouds): bytes,
  // and whether in the spill file (RunOdometry's spill_dir) or in memory.
  size_t keyframe_cloud_bytes = 0;
  bool keyframe_clouds_spilled = false;

  // GNSS: the log's fixes as observations (empty without a GNSS topic or with
  // odometry.gnss off), whether they were in the pose graph, and the
  // georeference (enu_from_map of the final poses; valid when it could be found).
  GnssObservations gnss;
  bool gnss_in_graph = false;
  GnssAlignment georeference;

  // The IMU–LiDAR time offset check (not run LiDAR-only).
  TimeOffsetEstimate time_offset;
  // Longest interval without IMU samples after the initialisation (s).
  double longest_imu_gap_s = 0;
  // What a user should know: a time offset, an IMU gap, LiDAR-only mode.
  std::vector<std::string> warnings;

  // Wall time (s): reading the log and the front-end (every scan), the time
  // offset check, and the back-end (loop closure, pose graph, map correction).
  double front_end_s = 0, time_offset_check_s = 0, back_end_s = 0;
};

// Called after each scan with the scans processed so far.
using OdometryProgress = std::function<void(size_t scans_done)>;

// Runs over the whole log. imu_from_lidar: the LiDAR pose in the IMU frame
// (input.imu_from_lidar_xyz_qxyzw); LiDAR-only, the map frame is the body
// frame of the first scan (not levelled). Throws Error when the log starts
// moving, or when no scan follows the initialisation.
// Semantic feedback (odometry.scan_labels): called on each scan as it is
// read, it may give the scan's cloud a `label` field (SemanticClass per
// point); the foliage of a labelled scan is then not registered.
using ScanLabeller = std::function<void(Scan* scan)>;

// A ScanLabeller taking the labels from a log of per-scan labels read in step
// with the survey (both in stamp order), matched by stamp. A matched message
// without a `label` field or with another point count than its scan is an
// Error naming the log. The reader must outlive the labeller.
ScanLabeller LabelsFromLog(io::SurveyReader& labels);

// `labeller`, when given, is called on every scan before it is used.
// `spill_dir`, when given, takes the keyframes' clouds for loop closure out
// of memory (KeyframeClouds): the stage's memory then stops growing with the
// survey's length once its ground is mapped.
OdometryResult RunOdometry(io::SurveyReader& reader, const config::OdometryOptions& options,
                           const Eigen::Isometry3d& imu_from_lidar, const OdometryProgress& progress = {},
                           const ScanLabeller& labeller = {}, const std::string& spill_dir = {});

}  // namespace forestinv::odometry
