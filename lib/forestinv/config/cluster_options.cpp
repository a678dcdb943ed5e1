#include "forestinv/config/cluster_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// Writes "key: must be <rule>" and returns false, so each check is one line.
bool Reject(std::string* why, const char* key, const char* rule) {
  *why = std::string(key) + ": must be " + rule;
  return false;
}

}  // namespace

bool ClusterOptions::Check(std::string* why) const {
  // Written as !(x > 0) so NaN fails too.
  if (!(eps_m > 0) || !std::isfinite(eps_m)) return Reject(why, "eps_m", "> 0");
  if (min_points < 1) return Reject(why, "min_points", ">= 1");
  if (!(band_min_height_m >= -10) || !std::isfinite(band_min_height_m)) {
    return Reject(why, "band_min_height_m", "a finite height >= -10");
  }
  if (!(band_max_height_m > band_min_height_m) || !std::isfinite(band_max_height_m)) {
    return Reject(why, "band_max_height_m", "> band_min_height_m");
  }
  if (!(max_base_height_m >= band_min_height_m) || !std::isfinite(max_base_height_m)) {
    return Reject(why, "max_base_height_m", ">= band_min_height_m");
  }
  if (min_cluster_points < 1) return Reject(why, "min_cluster_points", ">= 1");
  if (!(min_height_span_m >= 0) || !(min_height_span_m < band_max_height_m - band_min_height_m)) {
    return Reject(why, "min_height_span_m", ">= 0 and less than the band's height");
  }
  if (!(base_slice_m > 0)) return Reject(why, "base_slice_m", "> 0");
  if (!(split_slice_step_m > 0)) return Reject(why, "split_slice_step_m", "> 0");
  if (!(split_slice_thickness_m > 0)) return Reject(why, "split_slice_thickness_m", "> 0");
  if (split_min_slice_points < 6) return Reject(why, "split_min_slice_points", ">= 6");
  if (!(split_min_rms_m >= 0)) return Reject(why, "split_min_rms_m", ">= 0");
  if (!(split_max_rms_ratio > 0 && split_max_rms_ratio <= 1)) {
    return Reject(why, "split_max_rms_ratio", "in (0, 1]");
  }
  if (!(split_min_radius_m > 0)) return Reject(why, "split_min_radius_m", "> 0");
  if (!(split_max_radius_m > split_min_radius_m)) {
    return Reject(why, "split_max_radius_m", "> split_min_radius_m");
  }
  if (split_min_votes < 1) return Reject(why, "split_min_votes", ">= 1");
  // Votes are matched across slices by trying every pairing of circles: k! of them.
  if (split_max_stems < 1 || split_max_stems > 4) return Reject(why, "split_max_stems", "in [1, 4]");
  if (!(merge_max_gap_m >= 0)) return Reject(why, "merge_max_gap_m", ">= 0");
  if (!(merge_max_overlap_m >= 0)) return Reject(why, "merge_max_overlap_m", ">= 0");
  if (!(merge_max_offset_m >= 0)) return Reject(why, "merge_max_offset_m", ">= 0");
  if (!(merge_max_angle_deg >= 0 && merge_max_angle_deg <= 90)) {
    return Reject(why, "merge_max_angle_deg", "in [0, 90]");
  }
  return true;
}

}  // namespace forestinv::config
