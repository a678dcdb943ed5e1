#include "forestinv/core/geodesy.hpp"

#include <cmath>

namespace forestinv {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kE2 = kWgs84Flattening * (2.0 - kWgs84Flattening);  // first eccentricity squared

// Prime-vertical radius of curvature at geodetic latitude phi.
double PrimeVerticalRadius(double sin_phi) { return kWgs84SemiMajorM / std::sqrt(1.0 - kE2 * sin_phi * sin_phi); }

}  // namespace

Eigen::Vector3d EcefFromGeodetic(const Geodetic& g) {
  const double phi = g.latitude_deg * kDegToRad, lambda = g.longitude_deg * kDegToRad;
  const double sin_phi = std::sin(phi), cos_phi = std::cos(phi);
  const double n = PrimeVerticalRadius(sin_phi);
  return {(n + g.altitude_m) * cos_phi * std::cos(lambda), (n + g.altitude_m) * cos_phi * std::sin(lambda),
          (n * (1.0 - kE2) + g.altitude_m) * sin_phi};
}

Geodetic GeodeticFromEcef(const Eigen::Vector3d& e) {
  const double p = std::hypot(e.x(), e.y());
  double phi = std::atan2(e.z(), p * (1.0 - kE2));
  double h = 0;
  for (int i = 0; i < 10; ++i) {
    const double sin_phi = std::sin(phi), cos_phi = std::cos(phi);
    const double n = PrimeVerticalRadius(sin_phi);
    // h = p cos φ + z sin φ − a √(1 − e² sin² φ): no division by cos φ.
    h = p * cos_phi + e.z() * sin_phi - kWgs84SemiMajorM * std::sqrt(1.0 - kE2 * sin_phi * sin_phi);
    const double next = std::atan2(e.z(), p * (1.0 - kE2 * n / (n + h)));
    const bool done = std::abs(next - phi) < 1e-14;
    phi = next;
    if (done) break;
  }
  const double sin_phi = std::sin(phi);
  h = p * std::cos(phi) + e.z() * sin_phi - kWgs84SemiMajorM * std::sqrt(1.0 - kE2 * sin_phi * sin_phi);
  Geodetic g;
  g.latitude_deg = phi / kDegToRad;
  g.longitude_deg = std::atan2(e.y(), e.x()) / kDegToRad;
  g.altitude_m = h;
  return g;
}

LocalTangentFrame::LocalTangentFrame(const Geodetic& origin) : origin_(origin), origin_ecef_(EcefFromGeodetic(origin)) {
  const double phi = origin.latitude_deg * kDegToRad, lambda = origin.longitude_deg * kDegToRad;
  const double sp = std::sin(phi), cp = std::cos(phi), sl = std::sin(lambda), cl = std::cos(lambda);
  enu_from_ecef_ << -sl, cl, 0,  //
      -sp * cl, -sp * sl, cp,    //
      cp * cl, cp * sl, sp;
}

Eigen::Vector3d LocalTangentFrame::EnuFromGeodetic(const Geodetic& g) const {
  return enu_from_ecef_ * (EcefFromGeodetic(g) - origin_ecef_);
}

Geodetic LocalTangentFrame::GeodeticFromEnu(const Eigen::Vector3d& enu_m) const {
  return GeodeticFromEcef(origin_ecef_ + enu_from_ecef_.transpose() * enu_m);
}

}  // namespace forestinv
