#pragma once
// LiDAR-inertial odometry (config section "odometry"): IMU initialisation,
// the error-state Kalman filter's noise model, scan-to-map registration
// against the incremental k-d tree map, keyframes and the output map.
#include <array>
#include <string>

namespace forestinv::config {

struct OdometryOptions {
  // --- Initialisation from the still interval at the start of the log ---
  // IMU time averaged at the start for gravity and gyro bias (s); the platform
  // must stand still for at least this long.
  double init_still_s = 1.0;
  // The interval counts as still when the mean gyro rate is below this (rad/s:
  // above any gyro bias, below any turn)...
  double init_max_gyro_rad_s = 0.05;
  // ...and the gyro and accelerometer samples scatter around their means by less
  // than these RMS values (rad/s, m/s²: noise passes, motion does not).
  double init_max_gyro_rms_rad_s = 0.02;
  double init_max_accel_rms_m_s2 = 0.15;

  // --- IMU noise model (continuous-time densities, as Kalibr's) ---
  double gyro_noise_rad_s_sqrt_hz = 5e-4;
  double accel_noise_m_s2_sqrt_hz = 6e-3;
  double gyro_bias_walk_rad_s2_sqrt_hz = 5e-5;
  double accel_bias_walk_m_s3_sqrt_hz = 1e-3;
  // Prior 1-sigma of the biases after initialisation (for the gyro a floor: the
  // still interval's standard error is used when larger).
  double gyro_bias_prior_rad_s = 2e-4;
  double accel_bias_prior_m_s2 = 0.05;

  // --- Scan preparation ---
  // Points nearer or farther than these from the LiDAR are not registered (m).
  double min_range_m = 0.5;
  double max_range_m = 60.0;
  // Voxel size of the scan downsampling before registration (m).
  double scan_voxel_m = 0.2;
  // At most this many of a scan's voxel centroids, spread evenly over it, are
  // registered and go into the registration map (0 = all): a dense scan then
  // costs about as much as a sparse one. Simulated MID360 at 550k points/s
  // (20.6k points per scan, ~10k centroids; 2026-12-24, 2 threads): all
  // 20.7 ms per scan median, ATE 0.42 cm; 6000 14.3 ms, 0.45 cm; 4000 10.5 ms,
  // 0.49 cm. Was off by default: the sparser registration map seemed to
  // cost DBH over long surveys. 4000 against all, with the output-map filter (2026-12-24
  // evening): paper-birch-25m 3 min 12.3 -> 8.9 ms per scan, ATE 0.77 ->
  // 0.82 cm, DBH RMSE 0.33 -> 0.35 cm; its 10 min run 96 -> 77 s, ATE 0.87
  // -> 0.91 cm, DBH 0.24 -> 0.39 cm (98.99 % against 99.24 %); VLP-16
  // transect 11.3 -> 8.1 ms, ATE 3.73 -> 3.75 cm, DBH 0.40 -> 0.42 cm.
  // Inserting every centroid but registering 4000 kept the 3-min ATE (0.77)
  // but not its DBH (0.42 cm) and cost 9.9 ms per scan. With the tiled
  // registration map (2026-12-25): all 17.5 ms, 4000 8.7 ms (ATE as above);
  // with its buckets (same day): all 13.3 ms, 4000 6.8 ms; with the map
  // updates beside the next scan's preparation and fewer allocations (same
  // day): all 11.5-12.3 ms, 4000 6.4 ms. A default of 6000 (tried): 20k
  // survey 11.6 -> 7.9 ms per scan in `run`, ATE 0.42 -> 0.46 cm, DBH 0.50 ->
  // 0.49 cm, but a fifth of the datasheet surveys' scans have more than 6000
  // centroids and paper-birch-25m's DBH RMSE went 0.32 -> 0.37 cm. That
  // DBH change was noise (2026-12-25): on paper-birch-25m four trees of 28
  // move 1-1.7 cm between runs under any perturbation (scan_voxel_m 0.2 ->
  // 0.199 alone took its RMSE 0.32 -> 0.36; per tree the other 24 stay
  // within 0.05 cm), so compare runs tree by tree (evaluate inventory
  // --matches), not by RMSE. 7000 (the default since): the datasheet
  // surveys' scans never have more (paper-birch-25m 3 min, demo-small and
  // the VLP-16 transect byte-identical; its 10 min has 2 of 6000 scans
  // above), and the 20k survey went 11.7 -> 9.1 ms per scan (bench, A/B),
  // ATE 0.417 -> 0.436 cm, DBH RMSE 0.50 -> 0.54 cm, median error 0.30 ->
  // 0.37, inside what scan_voxel_m 0.199 / 0.201 alone gave (0.47-0.51,
  // 0.39). Choosing the registered points by their normals instead
  // (normal-space sampling from the normals earlier searches found where
  // each lands, every point still mapped; tried the same day) gave no
  // better accuracy for the time: 6000 10.2 ms, ATE 0.428 cm.
  int max_registration_points = 7000;
  // Semantic feedback: per-scan labels, from a log (one PointCloud2 topic
  // with a `label` field of our classes, a message per scan with its stamp and
  // point count, as the simulator's truth_labels.bag) or "network": each scan
  // labelled by the segmentation model as it is read (segment.model, else the
  // shipped model for the log's sensor). Foliage points of a labelled scan are
  // left out of registration, the registration map and the loop-closure
  // clouds (they stay in the output map): leaves move in the wind, stems and
  // ground do not. "" (default): every point is registered. Measured
  // 2026-12-24, `forestinv run` on simulated paper-birch-25m (MID360):
  //   - its 60 s with the foliage swaying 0.3 m (scene.wind_sway_m): ATE RMSE
  //     1.98 cm registering everything, 0.30 cm with the truth labels, 0.38
  //     cm with "network"; DBH RMSE 1.58 / 0.48 / 0.68 cm;
  //   - in still air, the 180 s demo loop: ATE 0.77 / 0.28 / 0.36 cm, DBH
  //     0.33 / 0.31 / 0.26 cm; the run 28 / 13 / 60 s (the network 21.5 ms
  //     per scan on 2 threads; the odometry itself 11 -> 7 ms per scan with
  //     the foliage out, its registration map 2.6 M -> 0.9 M points).
  // Foliage is most of a scan under a canopy and its planes are chance ones.
  // Not the default: the network's cost at stride 1 (twice the run time) and
  // DBH's bias moving up on long surveys (see scan_labels_stride). The result
  // does not depend on the thread count (demo-small at stride 5, 1 and 2
  // threads: trajectory and map byte-identical).
  std::string scan_labels = "";
  // With "network", only every N-th scan is run through the network; the
  // scans between take their foliage from the voxels (0.25 m, in the map
  // frame, placed with the IMU's prediction) that labelled scans mostly called
  // foliage (or, for a voxel they never saw, any of its 26 neighbours: leaves
  // sway out of their voxels). 180 s demo loop, stride 1 / 3 / 5: the run 60
  // / 42 / 25 s (28 s without feedback), ATE 0.36 / 0.31 / 0.30 cm, DBH RMSE
  // 0.26 / 0.23 / 0.26 cm; the 60 s survey in 0.3 m of wind at 5: ATE 0.37
  // cm, DBH 0.82 cm, 12 s (as fast as without feedback). On longer surveys
  // DBH moved the other way although ATE halved: 10 min at 5, ATE 0.87 ->
  // 0.40 cm, DBH RMSE 0.24 -> 0.37 cm, bias -0.04 -> +0.27 cm; demo-small
  // (40 s) ATE 0.54 -> 0.34 cm, DBH 0.52 -> 0.52 cm, bias +0.15 -> +0.39 cm.
  int scan_labels_stride = 1;

  // --- Scan-to-map registration (iterated error-state Kalman filter) ---
  // Map neighbours per point for the local plane (FAST-LIO2 uses 5; four
  // span a smaller patch, which matters on stems — see map_voxel_m).
  int plane_neighbours = 4;
  // A plane is used only when its farthest neighbour is within this (m)...
  double plane_max_neighbour_distance_m = 1.5;
  // ...and every neighbour lies within this of the fitted plane (m). Tight on
  // purpose: a "plane" through foliage or across a curved stem is where the
  // surface was seen from earlier viewpoints, and matching to it pulls each
  // scan back along the path. With 0.1 m the trajectory came out 0.3–0.5 %
  // short, arcs of a stem seen metres apart along the track closed in on its
  // centre and DBH read ~2 cm small; 0.03 m (with the 0.1 m map below):
  // scale error 0.14 %, DBH bias −0.5 cm (2026-12-20, simulated MID360).
  double plane_max_thickness_m = 0.03;
  // ...and the neighbours span two dimensions: their second principal spread
  // is at least this fraction of their largest (Plane::spread). For spinning
  // LiDARs (the vlp16 and os1-64 presets set 0.1): four returns strung along
  // one ring pass the thickness gate with a normal free about the ring. On a
  // simulated VLP-16 backpack transect 0.1 took ATE 5.2 -> 3.9 cm; on the
  // MID360's crossing scan lines it changed DBH the other way (paper-birch-25m
  // RMSE 0.30 -> 0.33 cm, its 10-minute version 0.48 -> 0.58 cm), so 0 here.
  double plane_min_spread = 0.0;
  // 1-sigma of a point-to-plane residual (m): range noise plus plane roughness.
  double point_noise_m = 0.03;
  // Residuals beyond this (m) are outliers and dropped.
  double max_residual_m = 0.3;
  // Filter iterations per scan, at most; it stops when the update is below
  // converge_translation_m and converge_rotation_deg.
  int max_iterations = 5;
  double converge_translation_m = 1e-3;
  double converge_rotation_deg = 0.01;

  // --- Map ---
  // On-tree voxel downsampling of the registration map (m): fine enough that
  // the plane's neighbours span a patch small enough to be flat. A plane
  // through points d apart on a stem of radius r lies ~d²/(8r) inside it
  // (1.3 cm for 0.2 m on a 15 cm stem), and those chords are what shorten
  // the trajectory. Sim(3) scale error on simulated paper-birch-25m, 30 s /
  // 180 s, with plane_neighbours 5 unless said (2026-12-22): 0.1 m 0.100 % /
  // 0.147 % (DBH RMSE 1.40 cm, bias −1.26); 0.07 m 0.078 %; 0.05 m 0.064 %
  // (DBH 0.87 / −0.78); 0.05 m with 4 neighbours 0.055 % / 0.082 % (DBH
  // 0.77 / −0.67, ATE 0.82 cm); 0.03 m with 4 neighbours 0.045 % / 0.069 %
  // (DBH 0.67 / −0.56) but the front-end's time 35 → 48 s for the 180 s.
  // The map is held as 8 m tiles of ikd-trees (odometry/tiled_map.hpp), each
  // voxel keeping its most central point. Keeping its first instead (tried
  // 2026-12-25): ATE 0.77 -> 0.69 cm on the 3-min loop and 0.87 -> 0.73 cm on
  // the 10-min one, ~10 % faster, but DBH RMSE 0.33 -> 0.42 and 0.23 -> 0.51 cm.
  double map_voxel_m = 0.05;
  // A registered point whose plane_neighbours nearest registration-map points
  // all lie within this distance (m) is not added to the map: its
  // neighbourhood is mapped densely enough, and what it would add is another
  // voxel of a surface already sampled around it, mostly the far side of the
  // range noise, which repeated passes otherwise keep filling. 0 adds every
  // point to its voxel (FAST-LIO2's rule); below map_voxel_m it changes
  // little (a voxel's nearest points are about a voxel apart). Simulated
  // surveys, 2 threads (2026-12-25), 0 -> 0.075: the 60 s 20k-point survey's
  // registration map 1.72 -> 1.38 M points, front-end 6.36 -> 5.64 s, ATE
  // 0.44 cm either way; paper-birch-25m 3 min 2.63 -> 1.99 M, front-end 11.8
  // -> 10.6 s, ATE 0.77 -> 0.76 cm, DBH RMSE 0.32 / 0.36 -> 0.36 / 0.40 cm
  // (two runs, scan_voxel_m 0.2 / 0.199: the same four trees that jump under
  // any perturbation; bias -0.19 / -0.16 -> -0.15 / -0.13); its 10 min 4.78
  // -> 3.48 M, ATE 0.87 -> 0.80 cm, DBH 0.23 -> 0.27 cm. 0.1 cost ATE (0.99
  // cm on the 3 min) and a tree. The spinning-LiDAR presets set 0: the
  // VLP-16 transect's ATE went 3.74 -> 3.87 cm with it (a ring maps its
  // neighbourhood densely along itself only).
  double map_dense_radius_m = 0.075;
  // Map points farther than this from the platform (along x or y) are deleted
  // from the registration map (m); 0 keeps everything.
  double map_radius_m = 0.0;
  // A budget on the registration map's growth (odometry/cube_budget.hpp): a
  // cube of map_cube_m admits at most map_cube_points voxels (0 = no budget),
  // so the map stops growing once the plot is mapped. Off by default: on the
  // simulated 10-minute paper-birch loop (2026-12-24) 200 kept the
  // registration map to 3.78 M points instead of 4.78 M, ATE 0.93 cm instead
  // of 0.87, DBH RMSE 0.40 cm instead of 0.48, but peak memory only 1.84 GB
  // instead of 1.90: at 5 cm both maps are still filling in (crowns, ground
  // seen from new angles) after ten loops, and the output map is not budgeted.
  double map_cube_m = 0.5;
  int map_cube_points = 0;
  // Voxel size of the output map (m): one point per voxel (see output_keep).
  double output_voxel_m = 0.05;
  // Which point a voxel of the output map keeps: "nearest", the one measured
  // from closest to the sensor (finest footprint, least range noise, and a
  // stem's points from around its closest approach, so from nearly one pose
  // rather than from poses metres of drift apart), or "first", the first
  // seen. DBH on simulated paper-birch-25m (2026-12-22): first RMSE 0.71 cm,
  // bias −0.61, mean relative accuracy 97.4 %; nearest 0.33 / −0.10 / 98.9 %.
  std::string output_keep = "nearest";
  // The output map leaves out a voxel hit fewer times than this fraction of
  // the most-hit of its 26 neighbours (0 keeps every voxel): the shell of
  // range noise either side of a surface, which fills over repeated passes
  // and fattened stems the longer a survey went on. DBH on simulated surveys
  // (2026-12-24), 0 -> 0.1: paper-birch-25m 10 min RMSE 0.48 -> 0.24 cm, bias
  // +0.24 -> -0.04, F1 0.98 -> 1.00; its 3 min 0.30 -> 0.33, bias -0.06 ->
  // -0.19; VLP-16 transect 0.54 -> 0.40, F1 0.983 -> 0.992; demo-small 0.45
  // -> 0.61, bias +0.27 -> +0.17. 0.05 and 0.2 did worse on the 10 minutes.
  double output_min_hit_fraction = 0.1;
  // A budget on the output map's growth like map_cube_points: a map_cube_m
  // cube admits at most this many output voxels (0 = no budget); a point that
  // would open a voxel in a full cube is left out. Off by default, like
  // map_cube_points. On the simulated 10-minute paper-birch loop (2026-12-25;
  // diagnostics.csv's map_points and output_map_voxels) without budgets the
  // registration map grew 1.06 M -> 3.48 M points from minute 1 to 10 (+0.16 M
  // in the tenth) and the output map 1.40 M -> 4.86 M voxels (+0.24 M); with
  // output 250 / registration 150 to 2.85 M (+0.08 M) and 4.18 M (+0.14 M),
  // ATE 0.80 -> 0.84 cm, peak memory about the same. Halved, the growth does
  // not stop: the cubes short of their budget (ground, bark) keep opening
  // voxels in their range-noise shell. 300 / 200 on the 3 minute loop left one
  // of 28 trees without a DBH.
  int output_cube_points = 0;

  // --- Keyframes ---
  double keyframe_distance_m = 1.0;
  double keyframe_angle_deg = 10.0;

  // --- Loop closure and pose graph (the batch back-end after the front-end) ---
  bool loop_closure = true;
  // A keyframe is a loop candidate of an earlier one within this distance of
  // it in the odometry frame (m)...
  double loop_search_radius_m = 6.0;
  // ...taken at least this long before it (s): nearer in time it is odometry.
  double loop_min_time_gap_s = 20.0;
  // Keyframe clouds (each keyframe's scans, in its body frame) are voxelised to
  // this (m). Fine for the same reason as map_voxel_m: with 0.2 m and the tight
  // plane gate, loops closed 35 of 44 candidates and their constraints made the
  // CTest loop survey worse (ATE 0.67 -> 0.99 cm); with 0.1 m: 44 of 44, 0.66 cm.
  // With the 0.05 m map and 4-neighbour planes the front-end alone gives 0.67
  // cm there, and 0.1 m loops made it 0.78 (Sim(3) scale error 0.133 -> 0.158
  // %: the loops' planes have the stems' chord bias too); 0.05 m: 0.66 cm.
  double loop_voxel_m = 0.05;
  // The source (the later keyframe's cloud) is voxelised coarser, to this (m):
  // the target's planes need the fine voxels, the source only enough points to
  // pin six degrees of freedom, and the ICP's cost is one kNN per source point
  // per iteration. 0 takes twice loop_voxel_m. On paper-birch-25m (24 loops)
  // 0.1 m -> 0.2 m cut the back-end from 9.8 to 5.8 s on one thread with the
  // same ATE (0.78 / 0.77 cm; 0.3 m: 0.79 cm).
  double loop_source_voxel_m = 0.2;
  // At most one candidate per this much path (m): on a second pass every
  // keyframe finds an earlier one, and each verification builds a target
  // submap and registers to it (0: every keyframe is a candidate). On
  // paper-birch-25m 3 m kept 9 of 24 candidates with the same ATE (0.77 cm)
  // and DBH (RMSE 0.30 / 0.29 cm); on its 10-minute version, 325 candidates
  // took the back-end 81 s.
  double loop_candidate_spacing_m = 3.0;
  // The source is the keyframe's cloud with this many neighbours on each side;
  // the target the candidate's with this many (keyframes).
  int loop_source_keyframes = 1;
  int loop_target_keyframes = 5;
  // Registration: point-to-plane ICP iterations, at most.
  int loop_max_iterations = 30;
  // A candidate is accepted when this fraction of its source points lies
  // within loop_inlier_distance_m of a target plane after registration...
  double loop_inlier_distance_m = 0.1;
  double loop_min_inlier_fraction = 0.5;
  // ...their RMS distance is below this (m)...
  double loop_max_rms_m = 0.05;
  // ...the registration constrains every direction (smallest eigenvalue of
  // the translation information per inlier; 1/3 is isotropic) by at least this...
  double loop_min_constraint = 0.02;
  // ...and it moved the odometry's guess by less than this (m): a larger jump
  // is more likely a match to a similar-looking place than drift.
  double loop_max_correction_m = 1.0;
  // Relative pose noise of consecutive keyframes in the pose graph, growing
  // with the square root of the distance between them: 1-sigma per sqrt(m).
  double graph_odometry_sigma_m = 0.005;
  double graph_odometry_sigma_deg = 0.02;
  // Noise of a verified loop constraint (1-sigma) and the Cauchy loss scale
  // (in sigmas) that bounds the pull of a wrong one.
  double graph_loop_sigma_m = 0.01;
  double graph_loop_sigma_deg = 0.05;
  double graph_loop_loss_sigmas = 3.0;
  // Roll and pitch of each keyframe are held to the filter's (gravity makes
  // them observable, so they do not drift) with this 1-sigma (deg).
  double graph_gravity_sigma_deg = 0.05;

  // --- GNSS (a sensor_msgs/NavSatFix topic in the log, input.gnss_topic) ---
  // Georeference the outputs from the fixes (odometry/georeference.json: the
  // map frame's pose in the east-north-up frame at the first fix, and WGS84
  // positions downstream). See odometry/gnss.hpp for why the fixes only tie
  // the frame by default.
  bool gnss = true;
  // The antenna in the body (IMU) frame (m).
  std::array<double, 3> gnss_antenna_in_body_m{0, 0, 0};
  // A fix's 1-sigma per axis is the root of its reported covariance, at least
  // this (m); a fix reporting none (covariance type UNKNOWN) takes the default;
  // a fix reporting worse than the maximum is dropped.
  double gnss_min_sigma_m = 0.3;
  double gnss_default_sigma_m = 3.0;
  double gnss_max_sigma_m = 30.0;
  // Cauchy loss scale (in sigmas) on every fix: multipath jumps of tens of
  // metres under a canopy do not pull the fit.
  double gnss_loss_sigmas = 3.0;
  // The fixes must span this much horizontally (m) for the heading to be found.
  double gnss_min_extent_m = 10.0;
  // Also constrain the keyframes by the fixes in the pose graph (for long
  // open transects, where the odometry's drift can exceed the GNSS error),
  // each fix's sigma multiplied by gnss_graph_sigma_scale: fixes seconds apart
  // share most of their error, so they are not independent (5 Hz fixes over a
  // 20 s correlation time: ~100 per independent one, so ×10).
  bool gnss_in_graph = false;
  double gnss_graph_sigma_scale = 10.0;

  // --- Time offset check ---
  // The IMU–LiDAR time offset left in the data is estimated from the scan
  // poses' rotation increments against the gyro; above this (s) a warning.
  // The estimate is shrunk towards zero (about half: the filter blends the
  // gyro into the poses), so the threshold is set below the offsets to catch.
  double time_offset_warn_s = 0.005;

  // --- LiDAR-only mode (a log without IMU): constant-velocity prediction ---
  // Prior 1-sigma of the prediction per scan (m, deg).
  double lidar_only_prediction_sigma_m = 0.2;
  double lidar_only_prediction_sigma_deg = 2.0;

  template <class V>
  void Visit(V& v) {
    v("init_still_s", init_still_s, "IMU time at the start averaged for gravity and gyro bias (s)");
    v("init_max_gyro_rad_s", init_max_gyro_rad_s, "still when the mean gyro rate is below this (rad/s)");
    v("init_max_gyro_rms_rad_s", init_max_gyro_rms_rad_s, "... and gyro scatter below this RMS (rad/s)");
    v("init_max_accel_rms_m_s2", init_max_accel_rms_m_s2, "... and accelerometer scatter below this RMS (m/s2)");
    v("gyro_noise_rad_s_sqrt_hz", gyro_noise_rad_s_sqrt_hz, "gyro white noise density");
    v("accel_noise_m_s2_sqrt_hz", accel_noise_m_s2_sqrt_hz, "accelerometer white noise density");
    v("gyro_bias_walk_rad_s2_sqrt_hz", gyro_bias_walk_rad_s2_sqrt_hz, "gyro bias random walk");
    v("accel_bias_walk_m_s3_sqrt_hz", accel_bias_walk_m_s3_sqrt_hz, "accelerometer bias random walk");
    v("gyro_bias_prior_rad_s", gyro_bias_prior_rad_s, "prior 1-sigma of the gyro bias (rad/s)");
    v("accel_bias_prior_m_s2", accel_bias_prior_m_s2, "prior 1-sigma of the accelerometer bias (m/s2)");
    v("min_range_m", min_range_m, "points nearer than this are not registered (m)");
    v("max_range_m", max_range_m, "points farther than this are not registered (m)");
    v("scan_voxel_m", scan_voxel_m, "voxel size of the scan downsampling for registration (m)");
    v("max_registration_points", max_registration_points,
      "register and map at most this many of a scan's voxel centroids, spread evenly (0 = all)");
    v("scan_labels", scan_labels,
      "per-scan labels: a label log, or network; foliage is then not registered (\"\" = off)");
    v("scan_labels_stride", scan_labels_stride,
      "scan_labels = network: label every N-th scan, the others from the labelled scans' voxels");
    v("plane_neighbours", plane_neighbours, "map neighbours per point for its local plane");
    v("plane_max_neighbour_distance_m", plane_max_neighbour_distance_m,
      "use a plane only when its farthest neighbour is within this (m)");
    v("plane_max_thickness_m", plane_max_thickness_m, "... and every neighbour within this of the plane (m)");
    v("plane_min_spread", plane_min_spread, "... and the neighbours' second principal spread at least this fraction of their largest");
    v("point_noise_m", point_noise_m, "1-sigma point-to-plane residual (m)");
    v("max_residual_m", max_residual_m, "residuals beyond this are outliers (m)");
    v("max_iterations", max_iterations, "filter iterations per scan, at most");
    v("converge_translation_m", converge_translation_m, "stop iterating below this update (m)");
    v("converge_rotation_deg", converge_rotation_deg, "... and this rotation update (deg)");
    v("map_voxel_m", map_voxel_m, "on-tree voxel downsampling of the registration map (m)");
    v("map_dense_radius_m", map_dense_radius_m,
      "a registered point whose nearest map points all lie within this (m) is not added to the registration map; 0 adds all");
    v("map_radius_m", map_radius_m, "delete map points farther than this from the platform (m); 0 keeps all");
    v("map_cube_m", map_cube_m, "side of the cubes the maps' point budgets are counted in (m)");
    v("map_cube_points", map_cube_points, "most registration-map voxels per map_cube_m cube (0 = no limit)");
    v("output_voxel_m", output_voxel_m, "voxel size of the output map (m)");
    v("output_keep", output_keep, "point each output-map voxel keeps: nearest (to the sensor) | first (seen)");
    v("output_min_hit_fraction", output_min_hit_fraction,
      "leave out output-map voxels hit fewer times than this fraction of their most-hit neighbour (0 keeps all)");
    v("output_cube_points", output_cube_points, "most output-map voxels per map_cube_m cube (0 = no limit)");
    v("keyframe_distance_m", keyframe_distance_m, "new keyframe after this distance (m)");
    v("keyframe_angle_deg", keyframe_angle_deg, "... or this rotation (deg)");
    v("loop_closure", loop_closure, "close loops and optimise the keyframe pose graph");
    v("loop_search_radius_m", loop_search_radius_m, "loop candidates within this distance in the odometry frame (m)");
    v("loop_min_time_gap_s", loop_min_time_gap_s, "... and at least this long before (s)");
    v("loop_candidate_spacing_m", loop_candidate_spacing_m, "at most one loop candidate per this much path (m); 0: every keyframe");
    v("loop_voxel_m", loop_voxel_m, "voxel size of the keyframe clouds registered for loops (m)");
    v("loop_source_voxel_m", loop_source_voxel_m, "voxel size of the loop registration's source cloud (m); 0: twice loop_voxel_m");
    v("loop_source_keyframes", loop_source_keyframes, "source: the keyframe and this many on each side");
    v("loop_target_keyframes", loop_target_keyframes, "target: the candidate and this many on each side");
    v("loop_max_iterations", loop_max_iterations, "loop registration iterations, at most");
    v("loop_inlier_distance_m", loop_inlier_distance_m, "a source point within this of a target plane is an inlier (m)");
    v("loop_min_inlier_fraction", loop_min_inlier_fraction, "accept a loop with at least this inlier fraction");
    v("loop_max_rms_m", loop_max_rms_m, "... inlier RMS below this (m)");
    v("loop_min_constraint", loop_min_constraint, "... weakest direction's information per inlier above this (1/3 isotropic)");
    v("loop_max_correction_m", loop_max_correction_m, "... and a change to the odometry's guess below this (m)");
    v("graph_odometry_sigma_m", graph_odometry_sigma_m, "keyframe-to-keyframe translation 1-sigma per sqrt(m)");
    v("graph_odometry_sigma_deg", graph_odometry_sigma_deg, "keyframe-to-keyframe rotation 1-sigma per sqrt(m) (deg)");
    v("graph_loop_sigma_m", graph_loop_sigma_m, "loop constraint translation 1-sigma (m)");
    v("graph_loop_sigma_deg", graph_loop_sigma_deg, "loop constraint rotation 1-sigma (deg)");
    v("graph_loop_loss_sigmas", graph_loop_loss_sigmas, "Cauchy loss scale of loop constraints (sigmas)");
    v("gnss", gnss, "georeference the outputs from the log's GNSS fixes, when it has them");
    v("gnss_antenna_in_body_m", gnss_antenna_in_body_m, "GNSS antenna position in the body (IMU) frame: x y z (m)");
    v("gnss_min_sigma_m", gnss_min_sigma_m, "floor on a fix's 1-sigma per axis (m)");
    v("gnss_default_sigma_m", gnss_default_sigma_m, "1-sigma of a fix that reports no covariance (m)");
    v("gnss_max_sigma_m", gnss_max_sigma_m, "fixes reporting a 1-sigma above this are dropped (m)");
    v("gnss_loss_sigmas", gnss_loss_sigmas, "Cauchy loss scale of the fixes (sigmas)");
    v("gnss_min_extent_m", gnss_min_extent_m, "georeference only when the fixes span this horizontally (m)");
    v("gnss_in_graph", gnss_in_graph, "also constrain the keyframes by the fixes in the pose graph");
    v("gnss_graph_sigma_scale", gnss_graph_sigma_scale, "fix sigma multiplier in the pose graph (correlated errors)");
    v("graph_gravity_sigma_deg", graph_gravity_sigma_deg, "keyframe roll/pitch held to the filter's with this 1-sigma (deg)");
    v("time_offset_warn_s", time_offset_warn_s, "warn when the estimated IMU-LiDAR time offset exceeds this (s)");
    v("lidar_only_prediction_sigma_m", lidar_only_prediction_sigma_m,
      "LiDAR-only: constant-velocity prediction 1-sigma per scan (m)");
    v("lidar_only_prediction_sigma_deg", lidar_only_prediction_sigma_deg, "... and rotation (deg)");
  }
  bool Check(std::string* why) const;
};

}  // namespace forestinv::config
