#include "forestinv/config/odometry_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

bool Reject(std::string* why, const char* key, const char* rule) {
  *why = std::string(key) + ": must be " + rule;
  return false;
}

// Written as !(x > 0) elsewhere so NaN fails; this also rejects infinity.
bool Positive(double x) { return x > 0 && std::isfinite(x); }

}  // namespace

bool OdometryOptions::Check(std::string* why) const {
  if (!Positive(init_still_s)) return Reject(why, "init_still_s", "> 0");
  if (!Positive(init_max_gyro_rad_s)) return Reject(why, "init_max_gyro_rad_s", "> 0");
  if (!Positive(init_max_gyro_rms_rad_s)) return Reject(why, "init_max_gyro_rms_rad_s", "> 0");
  if (!Positive(init_max_accel_rms_m_s2)) return Reject(why, "init_max_accel_rms_m_s2", "> 0");
  if (!Positive(gyro_noise_rad_s_sqrt_hz)) return Reject(why, "gyro_noise_rad_s_sqrt_hz", "> 0");
  if (!Positive(accel_noise_m_s2_sqrt_hz)) return Reject(why, "accel_noise_m_s2_sqrt_hz", "> 0");
  if (!Positive(gyro_bias_walk_rad_s2_sqrt_hz)) return Reject(why, "gyro_bias_walk_rad_s2_sqrt_hz", "> 0");
  if (!Positive(accel_bias_walk_m_s3_sqrt_hz)) return Reject(why, "accel_bias_walk_m_s3_sqrt_hz", "> 0");
  if (!Positive(gyro_bias_prior_rad_s)) return Reject(why, "gyro_bias_prior_rad_s", "> 0");
  if (!Positive(accel_bias_prior_m_s2)) return Reject(why, "accel_bias_prior_m_s2", "> 0");
  if (!(min_range_m >= 0) || !std::isfinite(min_range_m)) return Reject(why, "min_range_m", ">= 0");
  if (!(max_range_m > min_range_m)) return Reject(why, "max_range_m", "> min_range_m");
  if (!Positive(scan_voxel_m)) return Reject(why, "scan_voxel_m", "> 0");
  if (max_registration_points < 0) return Reject(why, "max_registration_points", ">= 0");
  if (scan_labels_stride < 1) return Reject(why, "scan_labels_stride", ">= 1");
  // Three points make a plane; more than 20 is a wide neighbourhood, not a local plane.
  if (plane_neighbours < 3 || plane_neighbours > 20) return Reject(why, "plane_neighbours", "in [3, 20]");
  if (!Positive(plane_max_neighbour_distance_m)) return Reject(why, "plane_max_neighbour_distance_m", "> 0");
  if (!Positive(plane_max_thickness_m)) return Reject(why, "plane_max_thickness_m", "> 0");
  if (!(plane_min_spread >= 0 && plane_min_spread < 1)) return Reject(why, "plane_min_spread", "in [0, 1)");
  if (!Positive(point_noise_m)) return Reject(why, "point_noise_m", "> 0");
  if (!Positive(max_residual_m)) return Reject(why, "max_residual_m", "> 0");
  if (max_iterations < 1 || max_iterations > 50) return Reject(why, "max_iterations", "in [1, 50]");
  if (!Positive(converge_translation_m)) return Reject(why, "converge_translation_m", "> 0");
  if (!Positive(converge_rotation_deg)) return Reject(why, "converge_rotation_deg", "> 0");
  if (!Positive(map_voxel_m)) return Reject(why, "map_voxel_m", "> 0");
  if (!(map_radius_m >= 0) || !std::isfinite(map_radius_m)) return Reject(why, "map_radius_m", ">= 0");
  if (!Positive(output_voxel_m)) return Reject(why, "output_voxel_m", "> 0");
  if (!(output_min_hit_fraction >= 0 && output_min_hit_fraction < 1)) {
    return Reject(why, "output_min_hit_fraction", "in [0, 1)");
  }
  if (!Positive(map_cube_m)) return Reject(why, "map_cube_m", "> 0");
  if (map_cube_points < 0) return Reject(why, "map_cube_points", ">= 0");
  if (output_cube_points < 0) return Reject(why, "output_cube_points", ">= 0");
  if (!(map_dense_radius_m >= 0) || !std::isfinite(map_dense_radius_m)) {
    return Reject(why, "map_dense_radius_m", ">= 0");
  }
  if (output_keep != "nearest" && output_keep != "first") {
    return Reject(why, "output_keep", "nearest or first");
  }
  if (!(keyframe_distance_m >= 0) || !std::isfinite(keyframe_distance_m)) {
    return Reject(why, "keyframe_distance_m", ">= 0");
  }
  if (!(keyframe_angle_deg >= 0 && keyframe_angle_deg <= 180)) return Reject(why, "keyframe_angle_deg", "in [0, 180]");
  if (!Positive(loop_search_radius_m)) return Reject(why, "loop_search_radius_m", "> 0");
  if (!(loop_min_time_gap_s >= 0) || !std::isfinite(loop_min_time_gap_s)) {
    return Reject(why, "loop_min_time_gap_s", ">= 0");
  }
  if (!(loop_candidate_spacing_m >= 0) || !std::isfinite(loop_candidate_spacing_m)) {
    return Reject(why, "loop_candidate_spacing_m", ">= 0");
  }
  if (!Positive(loop_voxel_m)) return Reject(why, "loop_voxel_m", "> 0");
  if (!(loop_source_voxel_m >= 0) || !std::isfinite(loop_source_voxel_m)) return Reject(why, "loop_source_voxel_m", ">= 0");
  if (loop_source_keyframes < 0 || loop_source_keyframes > 50) return Reject(why, "loop_source_keyframes", "in [0, 50]");
  if (loop_target_keyframes < 0 || loop_target_keyframes > 50) return Reject(why, "loop_target_keyframes", "in [0, 50]");
  if (loop_max_iterations < 1 || loop_max_iterations > 200) return Reject(why, "loop_max_iterations", "in [1, 200]");
  if (!Positive(loop_inlier_distance_m)) return Reject(why, "loop_inlier_distance_m", "> 0");
  if (!(loop_min_inlier_fraction >= 0 && loop_min_inlier_fraction <= 1)) {
    return Reject(why, "loop_min_inlier_fraction", "in [0, 1]");
  }
  if (!Positive(loop_max_rms_m)) return Reject(why, "loop_max_rms_m", "> 0");
  if (!(loop_min_constraint >= 0 && loop_min_constraint <= 1.0 / 3.0)) {
    return Reject(why, "loop_min_constraint", "in [0, 1/3]");
  }
  if (!Positive(loop_max_correction_m)) return Reject(why, "loop_max_correction_m", "> 0");
  if (!Positive(graph_odometry_sigma_m)) return Reject(why, "graph_odometry_sigma_m", "> 0");
  if (!Positive(graph_odometry_sigma_deg)) return Reject(why, "graph_odometry_sigma_deg", "> 0");
  if (!Positive(graph_loop_sigma_m)) return Reject(why, "graph_loop_sigma_m", "> 0");
  if (!Positive(graph_loop_sigma_deg)) return Reject(why, "graph_loop_sigma_deg", "> 0");
  if (!Positive(graph_loop_loss_sigmas)) return Reject(why, "graph_loop_loss_sigmas", "> 0");
  if (!Positive(graph_gravity_sigma_deg)) return Reject(why, "graph_gravity_sigma_deg", "> 0");
  for (const double x : gnss_antenna_in_body_m) {
    if (!std::isfinite(x) || std::abs(x) > 10.0) return Reject(why, "gnss_antenna_in_body_m", "within 10 m of the body");
  }
  if (!Positive(gnss_min_sigma_m)) return Reject(why, "gnss_min_sigma_m", "> 0");
  if (!Positive(gnss_default_sigma_m)) return Reject(why, "gnss_default_sigma_m", "> 0");
  if (!(gnss_max_sigma_m >= gnss_min_sigma_m) || !std::isfinite(gnss_max_sigma_m)) {
    return Reject(why, "gnss_max_sigma_m", ">= gnss_min_sigma_m");
  }
  if (!Positive(gnss_loss_sigmas)) return Reject(why, "gnss_loss_sigmas", "> 0");
  if (!(gnss_min_extent_m >= 0) || !std::isfinite(gnss_min_extent_m)) return Reject(why, "gnss_min_extent_m", ">= 0");
  if (!Positive(gnss_graph_sigma_scale)) return Reject(why, "gnss_graph_sigma_scale", "> 0");
  if (!Positive(time_offset_warn_s)) return Reject(why, "time_offset_warn_s", "> 0");
  if (!Positive(lidar_only_prediction_sigma_m)) return Reject(why, "lidar_only_prediction_sigma_m", "> 0");
  if (!Positive(lidar_only_prediction_sigma_deg)) return Reject(why, "lidar_only_prediction_sigma_deg", "> 0");
  return true;
}

}  // namespace forestinv::config
