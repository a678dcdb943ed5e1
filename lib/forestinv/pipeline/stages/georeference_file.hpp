#pragma once
// odometry/georeference.json read back: where the map frame sits on the Earth
// (written by the odometry stage from the log's GNSS fixes; see
// odometry/gnss.hpp), for the report's latitude/longitude and run's headline.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "forestinv/core/geodesy.hpp"

namespace forestinv::pipeline {

struct MapGeoreference {
  bool georeferenced = false;
  std::string reason;  // why not, when not
  uint64_t fixes = 0;  // GNSS fixes in the log
  // When georeferenced: the ENU frame's origin, the map frame's pose in it,
  // and the fit's inlier count and horizontal residual RMS.
  Geodetic origin;
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();
  uint64_t observations = 0;
  double residual_rms_horizontal_m = 0;

  // A map-frame point (m) in WGS84.
  Geodetic GeodeticOf(const Eigen::Vector3d& map_point_m) const;
};

// Throws Error naming the file when it cannot be read or is not one.
MapGeoreference ReadGeoreferenceFile(const std::string& path);

}  // namespace forestinv::pipeline
