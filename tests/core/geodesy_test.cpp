// WGS84 geodesy against closed-form points and published arc lengths.
#include "forestinv/core/geodesy.hpp"

#include <gtest/gtest.h>

namespace forestinv {
namespace {

TEST(Geodesy, EcefOfTheEquatorAndThePoleAreTheEllipsoidsAxes) {
  const Eigen::Vector3d equator = EcefFromGeodetic({0, 0, 0});
  EXPECT_NEAR(equator.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(equator.y(), 0.0, 1e-6);
  EXPECT_NEAR(equator.z(), 0.0, 1e-6);
  const Eigen::Vector3d east = EcefFromGeodetic({0, 90, 100});
  EXPECT_NEAR(east.y(), 6378237.0, 1e-6);
  const Eigen::Vector3d pole = EcefFromGeodetic({90, 0, 0});
  EXPECT_NEAR(pole.z(), 6356752.314245, 1e-5);  // semi-minor axis b = a (1 − f)
  EXPECT_NEAR(pole.head<2>().norm(), 0.0, 1e-6);
}

TEST(Geodesy, RoundTripsToMicrometres) {
  for (const Geodetic g : {Geodetic{60.1867, 24.8277, 35.2}, Geodetic{-33.9, 151.2, 0}, Geodetic{89.9999, -120, 2000},
                           Geodetic{-90, 0, -50}, Geodetic{0.5, 179.9, 8848}}) {
    const Geodetic back = GeodeticFromEcef(EcefFromGeodetic(g));
    EXPECT_NEAR(back.latitude_deg, g.latitude_deg, 1e-11);
    if (std::abs(g.latitude_deg) < 90) {
      EXPECT_NEAR(back.longitude_deg, g.longitude_deg, 1e-11);
    }
    EXPECT_NEAR(back.altitude_m, g.altitude_m, 1e-6);
  }
}

TEST(Geodesy, TangentFrameMatchesPublishedDegreeLengthsAt45Degrees) {
  // One degree at 45° on the WGS84 ellipsoid: 111.132 km of latitude, 78.847
  // km of longitude (e.g. the table in Wikipedia's "Latitude"); a thousandth
  // of a degree is short enough that chord and arc agree to 0.1 mm.
  const LocalTangentFrame frame({45, 10, 0});
  const Eigen::Vector3d north = frame.EnuFromGeodetic({45.001, 10, 0});
  EXPECT_NEAR(north.y(), 111.132, 0.001);
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  const Eigen::Vector3d east = frame.EnuFromGeodetic({45, 10.001, 0});
  EXPECT_NEAR(east.x(), 78.847, 0.001);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);  // the parallel curves away from the east axis...
  EXPECT_LT(east.z(), 0.0);          // ...and below the tangent plane
  const Eigen::Vector3d up = frame.EnuFromGeodetic({45, 10, 10});
  // 200 m up, a degree is (R + 200) / R longer.
  const Eigen::Vector3d high_north = LocalTangentFrame({45, 10, 200}).EnuFromGeodetic({45.001, 10, 200});
  EXPECT_NEAR(high_north.y() / north.y(), 1.0 + 200 / 6367000.0, 2e-7);
  EXPECT_NEAR(up.z(), 10.0, 1e-6);
  EXPECT_NEAR(up.head<2>().norm(), 0.0, 1e-6);
  const Eigen::Vector3d enu(123.4, -56.7, 8.9);
  const Eigen::Vector3d back = frame.EnuFromGeodetic(frame.GeodeticFromEnu(enu));
  EXPECT_LT((back - enu).norm(), 1e-6);
}

}  // namespace
}  // namespace forestinv
