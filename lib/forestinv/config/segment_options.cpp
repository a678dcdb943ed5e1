#include "forestinv/config/segment_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// Writes "key: must be <rule>" and returns false, so each check is one line.
bool Reject(std::string* why, const char* key, const char* rule) {
  *why = std::string(key) + ": must be " + rule;
  return false;
}

// x > 0 and finite; written so NaN fails.
bool Positive(double x) { return x > 0 && std::isfinite(x); }
bool NonNegative(double x) { return x >= 0 && std::isfinite(x); }

}  // namespace

bool SegmentOptions::Check(std::string* why) const {
  if (method != "auto" && method != "network" && method != "geometric" && method != "labels") {
    return Reject(why, "method", "auto, network, geometric or labels");
  }
  if (sensor.empty()) return Reject(why, "sensor", "auto or a sensor name");
  if (network_scan_stride < 1) return Reject(why, "network_scan_stride", ">= 1");
  if (network_min_points < 0) return Reject(why, "network_min_points", ">= 0");
  if (!Positive(fusion_voxel_m)) return Reject(why, "fusion_voxel_m", "> 0");
  if (!Positive(fusion_range_scale_m)) return Reject(why, "fusion_range_scale_m", "> 0");
  if (!Positive(ground_cell_size_m)) return Reject(why, "ground_cell_size_m", "> 0");
  if (!(ground_window_m >= ground_cell_size_m) || !std::isfinite(ground_window_m)) {
    return Reject(why, "ground_window_m", ">= ground_cell_size_m");
  }
  if (!Positive(ground_seed_tolerance_m)) return Reject(why, "ground_seed_tolerance_m", "> 0");
  if (!Positive(ground_below_tolerance_m)) return Reject(why, "ground_below_tolerance_m", "> 0");
  if (!NonNegative(ground_max_height_m)) return Reject(why, "ground_max_height_m", ">= 0");
  if (!Positive(voxel_size_m)) return Reject(why, "voxel_size_m", "> 0");
  // The neighbourhood is a ball of voxels: at least the voxel's own neighbours,
  // and not so many voxels (reach ≤ 6) that a query reads thousands.
  if (!(pca_radius_m >= voxel_size_m && pca_radius_m <= 6 * voxel_size_m)) {
    return Reject(why, "pca_radius_m", "between voxel_size_m and 6 * voxel_size_m");
  }
  if (pca_min_points < 3) return Reject(why, "pca_min_points", ">= 3");
  if (fine_scale_min_points < 0) return Reject(why, "fine_scale_min_points", ">= 0");
  if (!(trunk_min_height_m >= ground_max_height_m) || !std::isfinite(trunk_min_height_m)) {
    return Reject(why, "trunk_min_height_m", ">= ground_max_height_m");
  }
  if (!(trunk_max_height_m > trunk_min_height_m) || !std::isfinite(trunk_max_height_m)) {
    return Reject(why, "trunk_max_height_m", "> trunk_min_height_m");
  }
  if (!(trunk_max_tilt_deg > 0 && trunk_max_tilt_deg < 90)) return Reject(why, "trunk_max_tilt_deg", "in (0, 90)");
  if (!(trunk_tube_min_linearity >= 0 && trunk_tube_min_linearity < 1)) {
    return Reject(why, "trunk_tube_min_linearity", "in [0, 1)");
  }
  if (!(trunk_tube_min_roundness >= 0 && trunk_tube_min_roundness <= 1)) {
    return Reject(why, "trunk_tube_min_roundness", "in [0, 1]");
  }
  if (!(trunk_tube_max_radius_m > 0)) return Reject(why, "trunk_tube_max_radius_m", "> 0");
  if (!(trunk_max_scatter > 0 && trunk_max_scatter <= 1.0 / 3)) {
    return Reject(why, "trunk_max_scatter", "in (0, 1/3]");
  }
  if (!NonNegative(trunk_min_span_m)) return Reject(why, "trunk_min_span_m", ">= 0");
  if (trunk_min_points < 1) return Reject(why, "trunk_min_points", ">= 1");
  if (!(trunk_grow_tilt_deg >= trunk_max_tilt_deg && trunk_grow_tilt_deg < 90)) {
    return Reject(why, "trunk_grow_tilt_deg", "in [trunk_max_tilt_deg, 90)");
  }
  if (trunk_grow_steps < 0) return Reject(why, "trunk_grow_steps", ">= 0");
  if (!NonNegative(trunk_grow_above_m)) return Reject(why, "trunk_grow_above_m", ">= 0");
  if (!(other_max_height_m >= ground_max_height_m) || !std::isfinite(other_max_height_m)) {
    return Reject(why, "other_max_height_m", ">= ground_max_height_m");
  }
  if (!(other_max_scatter >= 0 && other_max_scatter <= 1.0 / 3)) {
    return Reject(why, "other_max_scatter", "in [0, 1/3]");
  }
  if (!(debris_min_height_m > 0) || !(debris_min_height_m < other_max_height_m)) {
    return Reject(why, "debris_min_height_m", "> 0 and < other_max_height_m");
  }
  if (!(debris_min_area_m2 >= 0) || !std::isfinite(debris_min_area_m2)) {
    return Reject(why, "debris_min_area_m2", ">= 0");
  }
  if (!(stem_tracking_slice_m > 0) || !std::isfinite(stem_tracking_slice_m)) {
    return Reject(why, "stem_tracking_slice_m", "> 0");
  }
  if (!(stem_tracking_tolerance_m > 0) || !std::isfinite(stem_tracking_tolerance_m)) {
    return Reject(why, "stem_tracking_tolerance_m", "> 0");
  }
  if (stem_tracking_max_gap < 1) return Reject(why, "stem_tracking_max_gap", ">= 1");
  return true;
}

}  // namespace forestinv::config
