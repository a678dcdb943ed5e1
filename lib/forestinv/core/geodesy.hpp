#pragma once
// WGS84 geodesy for georeferencing: geodetic (latitude, longitude, ellipsoidal
// height, as sensor_msgs/NavSatFix gives them) to Earth-centred Earth-fixed
// (ECEF) and back, and a local east-north-up (ENU) tangent frame at an
// origin. Exact transforms (no flat-earth approximation): over a plot the
// tangent plane's curvature drop is below a millimetre per 100 m anyway, and
// exactness keeps round trips at the micrometre level.
#include <Eigen/Core>

namespace forestinv {

struct Geodetic {
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;  // altitude above the WGS84 ellipsoid
};

inline constexpr double kWgs84SemiMajorM = 6378137.0;
inline constexpr double kWgs84Flattening = 1.0 / 298.257223563;

Eigen::Vector3d EcefFromGeodetic(const Geodetic& g);
// Iterative (converges to below 1e-12 rad in a few steps anywhere above the
// Earth's centre); the height formula stays exact at the poles.
Geodetic GeodeticFromEcef(const Eigen::Vector3d& ecef_m);

// The ENU frame at `origin`: x east, y north, z up along the ellipsoid normal.
class LocalTangentFrame {
 public:
  explicit LocalTangentFrame(const Geodetic& origin);
  const Geodetic& Origin() const { return origin_; }
  Eigen::Vector3d EnuFromGeodetic(const Geodetic& g) const;
  Geodetic GeodeticFromEnu(const Eigen::Vector3d& enu_m) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d enu_from_ecef_;
};

}  // namespace forestinv
