#include "forestinv/config/dem_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

bool Fail(std::string* why, const std::string& message) {
  *why = message;
  return false;
}

}  // namespace

// Comparisons are written as !(x > lo) so that NaN fails them too.
bool DemOptions::Check(std::string* why) const {
  if (!(cell_size_m > 0) || !std::isfinite(cell_size_m)) return Fail(why, "cell_size_m: must be > 0");
  if (!(thin_cell_m > 0) || !std::isfinite(thin_cell_m)) return Fail(why, "thin_cell_m: must be > 0");
  if (!(neighbour_radius_m > 0) || !std::isfinite(neighbour_radius_m)) {
    return Fail(why, "neighbour_radius_m: must be > 0");
  }
  if (!(neighbour_radius_m >= thin_cell_m)) {
    return Fail(why, "neighbour_radius_m: must be >= thin_cell_m (a thinned point needs neighbours)");
  }
  if (!(slope_radius_m >= neighbour_radius_m) || !std::isfinite(slope_radius_m)) {
    return Fail(why, "slope_radius_m: must be >= neighbour_radius_m");
  }
  if (!(max_above_neighbours_m > 0)) return Fail(why, "max_above_neighbours_m: must be > 0");
  if (!(max_below_neighbours_m > 0)) return Fail(why, "max_below_neighbours_m: must be > 0");
  if (min_neighbours < 3) return Fail(why, "min_neighbours: must be >= 3 (a plane needs three points)");
  if (!(max_tin_edge_m > 0)) return Fail(why, "max_tin_edge_m: must be > 0");
  if (!(max_extrapolation_m >= 0) || !std::isfinite(max_extrapolation_m)) {
    return Fail(why, "max_extrapolation_m: must be >= 0");
  }
  if (!(max_distance_to_ground_m > 0) || !std::isfinite(max_distance_to_ground_m)) {
    return Fail(why, "max_distance_to_ground_m: must be > 0");
  }
  if (!(height_fill_m >= 0) || !std::isfinite(height_fill_m)) return Fail(why, "height_fill_m: must be >= 0");
  if (!(hillshade_azimuth_deg >= 0 && hillshade_azimuth_deg <= 360)) {
    return Fail(why, "hillshade_azimuth_deg: must be in [0, 360]");
  }
  if (!(hillshade_altitude_deg > 0 && hillshade_altitude_deg <= 90)) {
    return Fail(why, "hillshade_altitude_deg: must be in (0, 90]");
  }
  return true;
}

}  // namespace forestinv::config
