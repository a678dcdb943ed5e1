#include "forestinv/config/report_options.hpp"

#include <cmath>

namespace forestinv::config {

namespace {

// Writes "key: must be <rule>" and returns false, so each check is one line.
bool Reject(std::string* why, const char* key, const char* rule) {
  *why = std::string(key) + ": must be " + rule;
  return false;
}

// Twice the signed area of the closed polygon x0, y0, x1, y1, ... (shoelace).
double TwiceSignedArea(const std::vector<double>& xy) {
  const size_t n = xy.size() / 2;
  double sum = 0;
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    sum += xy[2 * i] * xy[2 * j + 1] - xy[2 * j] * xy[2 * i + 1];
  }
  return sum;
}

}  // namespace

bool ReportOptions::Check(std::string* why) const {
  // Written as !(x > 0) so NaN fails too.
  if (!(dbh_class_width_cm > 0) || !std::isfinite(dbh_class_width_cm)) {
    return Reject(why, "dbh_class_width_cm", "> 0");
  }
  if (!(min_dbh_cm >= 0) || !std::isfinite(min_dbh_cm)) return Reject(why, "min_dbh_cm", ">= 0");
  if (!boundary_xy_m.empty()) {
    if (boundary_xy_m.size() % 2 != 0 || boundary_xy_m.size() < 6) {
      return Reject(why, "boundary_xy_m", "empty or x, y pairs of at least three vertices");
    }
    for (double c : boundary_xy_m) {
      if (!std::isfinite(c)) return Reject(why, "boundary_xy_m", "finite coordinates");
    }
    if (!(std::abs(TwiceSignedArea(boundary_xy_m)) > 0)) {
      return Reject(why, "boundary_xy_m", "a polygon with an area");
    }
  }
  if (map_image_size_px < 100 || map_image_size_px > 8000) {
    return Reject(why, "map_image_size_px", "in [100, 8000]");
  }
  return true;
}

}  // namespace forestinv::config
