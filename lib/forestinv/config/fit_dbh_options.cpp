#include "forestinv/config/fit_dbh_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// Sets *why to "key: message" and returns false, so each check is one line.
bool Fail(std::string* why, const char* key, const std::string& message) {
  *why = std::string(key) + ": " + message;
  return false;
}

// Finite and > 0 (NaN and infinity fail, whatever the comparison).
bool Positive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

bool FitDbhOptions::Check(std::string* why) const {
  if (!Positive(breast_height_m)) return Fail(why, "breast_height_m", "must be > 0");
  if (!Positive(slice_thickness_m)) return Fail(why, "slice_thickness_m", "must be > 0");
  if (slice_offsets_m.empty()) return Fail(why, "slice_offsets_m", "must hold at least one offset");
  for (double o : slice_offsets_m) {
    if (!std::isfinite(o)) return Fail(why, "slice_offsets_m", "must be finite");
    if (!(breast_height_m + o > 0)) {
      return Fail(why, "slice_offsets_m",
                  "must put every slice above the ground (breast_height_m + offset > 0)");
    }
  }
  if (!(std::isfinite(axis_min_height_m) && axis_min_height_m >= 0))
    return Fail(why, "axis_min_height_m", "must be >= 0");
  if (!(std::isfinite(axis_max_height_m) && axis_max_height_m > axis_min_height_m)) {
    return Fail(why, "axis_max_height_m", "must be > axis_min_height_m");
  }
  if (!Positive(axis_step_m)) return Fail(why, "axis_step_m", "must be > 0");
  if ((axis_max_height_m - axis_min_height_m) / axis_step_m < 1.0) {
    return Fail(why, "axis_step_m", "must leave at least two axis slices between the min and max heights");
  }
  if (!(max_lean_deg > 0 && max_lean_deg < 90)) return Fail(why, "max_lean_deg", "must be in (0, 90)");
  if (ransac_iterations < 1) return Fail(why, "ransac_iterations", "must be >= 1");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) {
    return Fail(why, "ransac_confidence", "must be in (0, 1)");
  }
  if (!Positive(ransac_threshold_m)) return Fail(why, "ransac_threshold_m", "must be > 0");
  if (robust_loss != "huber" && robust_loss != "cauchy" && robust_loss != "none") {
    return Fail(why, "robust_loss", "must be huber, cauchy or none (got \"" + robust_loss + "\")");
  }
  if (!Positive(robust_loss_scale_m)) return Fail(why, "robust_loss_scale_m", "must be > 0");
  if (max_solver_iterations < 1) return Fail(why, "max_solver_iterations", "must be >= 1");
  if (!Positive(min_radius_m)) return Fail(why, "min_radius_m", "must be > 0");
  if (!(std::isfinite(max_radius_m) && max_radius_m > min_radius_m))
    return Fail(why, "max_radius_m", "must be > min_radius_m");
  if (min_points < 3) return Fail(why, "min_points", "must be >= 3 (a circle needs three points)");
  if (!(min_arc_coverage_deg >= 0 && min_arc_coverage_deg <= 360)) {
    return Fail(why, "min_arc_coverage_deg", "must be in [0, 360]");
  }
  if (!Positive(max_taper_residual_m)) return Fail(why, "max_taper_residual_m", "must be > 0");
  if (!(std::isfinite(max_taper_slope) && max_taper_slope >= 0))
    return Fail(why, "max_taper_slope", "must be >= 0");
  if (min_slices < 1) return Fail(why, "min_slices", "must be >= 1");
  if (min_slices > static_cast<int>(slice_offsets_m.size())) {
    return Fail(why, "min_slices", "must not exceed the number of slice_offsets_m");
  }
  if (!Positive(max_rmse_m)) return Fail(why, "max_rmse_m", "must be > 0");
  if (noise_model != "range" && noise_model != "isotropic") {
    return Fail(why, "noise_model", "must be range or isotropic (got \"" + noise_model + "\")");
  }
  if (!Positive(ellipse_prior_fraction)) return Fail(why, "ellipse_prior_fraction", "must be > 0");
  if (!Positive(crown_radius_m)) return Fail(why, "crown_radius_m", "must be > 0");
  if (!(height_percentile > 0 && height_percentile <= 100)) {
    return Fail(why, "height_percentile", "must be in (0, 100]");
  }
  return true;
}

}  // namespace forestinv::config
