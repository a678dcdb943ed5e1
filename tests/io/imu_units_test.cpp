#include "forestinv/io/imu_units.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

using ::testing::HasSubstr;

struct Samples {
  std::vector<Eigen::Vector3d> accel, gyro;
};

// A still IMU tilted by 10 degrees, with vibration of ±0.5 % of g.
Samples Still(double gravity, size_t n) {
  Samples s;
  const double tilt = 10.0 * M_PI / 180.0;
  for (size_t i = 0; i < n; ++i) {
    const double wobble = 1.0 + 0.005 * std::sin(0.7 * double(i));
    s.accel.push_back(gravity * wobble * Eigen::Vector3d(std::sin(tilt), 0, std::cos(tilt)));
    s.gyro.push_back(Eigen::Vector3d(0.002, -0.001, 0.003));
  }
  return s;
}

TEST(ImuUnits, DetectsMetersPerSecondSquared) {
  const Samples s = Still(kStandardGravityMs2, 400);
  const AccelUnitResult r = DetectAccelUnit(s.accel, s.gyro, "auto", "bag: /imu");
  EXPECT_EQ(r.unit, AccelUnit::kMetersPerSecond2);
  EXPECT_NEAR(r.gravity_norm, kStandardGravityMs2, 0.01);
  EXPECT_EQ(r.samples_used, 400u);
  EXPECT_FALSE(r.forced);
  EXPECT_STREQ(AccelUnitName(r.unit), "m/s2");
  EXPECT_EQ(AccelUnitToMs2(r.unit), 1.0);
}

TEST(ImuUnits, DetectsG) {
  const Samples s = Still(1.0, 200);
  const AccelUnitResult r = DetectAccelUnit(s.accel, s.gyro, "auto", "bag: /imu");
  EXPECT_EQ(r.unit, AccelUnit::kG);
  EXPECT_NEAR(r.gravity_norm, 1.0, 0.001);
  EXPECT_STREQ(AccelUnitName(r.unit), "g");
  EXPECT_DOUBLE_EQ(AccelUnitToMs2(r.unit), 9.80665);
}

TEST(ImuUnits, UsesStillSamplesOnly) {
  // Half the samples are taken while the platform swings (large gyro, 1.6 g);
  // the still half alone decides.
  Samples s = Still(1.0, 100);
  for (size_t i = 0; i < 100; ++i) {
    s.accel.push_back(Eigen::Vector3d(0, 1.2, 1.05));
    s.gyro.push_back(Eigen::Vector3d(0, 2.0, 0));
  }
  const AccelUnitResult r = DetectAccelUnit(s.accel, s.gyro, "auto", "bag: /imu");
  EXPECT_EQ(r.unit, AccelUnit::kG);
  EXPECT_EQ(r.samples_used, 100u);
  EXPECT_NEAR(r.gravity_norm, 1.0, 0.001);
}

TEST(ImuUnits, RejectsShocks) {
  Samples s = Still(kStandardGravityMs2, 100);
  s.accel[10] = Eigen::Vector3d(0, 0, 80.0);  // a knock on the housing
  const AccelUnitResult r = DetectAccelUnit(s.accel, s.gyro, "auto", "bag: /imu");
  EXPECT_EQ(r.samples_used, 99u);
  EXPECT_NEAR(r.gravity_norm, kStandardGravityMs2, 0.01);
}

TEST(ImuUnits, NeitherUnitThrows) {
  const Samples s = Still(4.2, 100);
  try {
    DetectAccelUnit(s.accel, s.gyro, "auto", "bag.bag: /imu");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bag.bag: /imu"));
    EXPECT_THAT(e.what(), HasSubstr("is 4.2"));
    EXPECT_THAT(e.what(), HasSubstr("input.imu_accel_unit"));
  }
}

TEST(ImuUnits, ForcedUnitIsHonoured) {
  const Samples s = Still(kStandardGravityMs2, 50);
  const AccelUnitResult r = DetectAccelUnit(s.accel, s.gyro, "g", "bag: /imu");
  EXPECT_EQ(r.unit, AccelUnit::kG);
  EXPECT_TRUE(r.forced);
  EXPECT_NEAR(r.gravity_norm, kStandardGravityMs2, 0.01);  // still reported
  // A forced unit needs no samples and accepts odd magnitudes.
  EXPECT_EQ(DetectAccelUnit({}, {}, "m/s2", "bag: /imu").unit, AccelUnit::kMetersPerSecond2);
  const Samples odd = Still(4.2, 50);
  EXPECT_EQ(DetectAccelUnit(odd.accel, odd.gyro, "m/s2", "bag: /imu").unit, AccelUnit::kMetersPerSecond2);
}

TEST(ImuUnits, NoSamplesOrBadOptionThrows) {
  EXPECT_THROW(DetectAccelUnit({}, {}, "auto", "bag: /imu"), Error);
  const Samples s = Still(1.0, 20);
  EXPECT_THROW(DetectAccelUnit(s.accel, s.gyro, "ms2", "bag: /imu"), Error);
}

}  // namespace
}  // namespace forestinv::io
