#include "forestinv/io/imu_units.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

// Below ~6 deg/s the platform is close enough to still that |accel| is gravity
// within a few percent; a handheld scanner at rest shows ~0.01 rad/s.
constexpr double kStillGyroRadS = 0.1;
// Fewer still samples than this (a platform moving from the first sample):
// use all of them, since motion averages out over a couple of seconds.
constexpr size_t kMinStillSamples = 10;
// Samples further than this fraction from the median are shocks, not gravity.
constexpr double kOutlierFraction = 0.25;
// Accepted gravity magnitudes: a badly calibrated IMU is off by a few percent,
// latitude changes g by 0.5 %, so ±15 % separates the units safely.
constexpr double kTolerance = 0.15;

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

const char* AccelUnitName(AccelUnit unit) { return unit == AccelUnit::kG ? "g" : "m/s2"; }

double AccelUnitToMs2(AccelUnit unit) { return unit == AccelUnit::kG ? kStandardGravityMs2 : 1.0; }

AccelUnitResult DetectAccelUnit(const std::vector<Eigen::Vector3d>& accel_raw,
                                const std::vector<Eigen::Vector3d>& gyro_rad_s, const std::string& forced,
                                const std::string& where) {
  if (forced != "auto" && forced != "g" && forced != "m/s2") {
    throw Error(where + ": input.imu_accel_unit must be auto, g or m/s2 (got \"" + forced + "\")");
  }
  AccelUnitResult result;
  result.forced = forced != "auto";
  if (result.forced) result.unit = forced == "g" ? AccelUnit::kG : AccelUnit::kMetersPerSecond2;

  std::vector<double> still, all;
  for (size_t i = 0; i < accel_raw.size(); ++i) {
    const double norm = accel_raw[i].norm();
    if (!std::isfinite(norm)) continue;
    all.push_back(norm);
    if (i < gyro_rad_s.size() && gyro_rad_s[i].norm() < kStillGyroRadS) still.push_back(norm);
  }
  const std::vector<double>& norms = still.size() >= kMinStillSamples ? still : all;
  if (norms.empty()) {
    if (result.forced) return result;
    throw Error(where +
                ": no IMU samples to tell the acceleration unit from; set "
                "input.imu_accel_unit to g or m/s2");
  }
  const double median = Median(norms);
  double sum = 0;
  for (const double n : norms) {
    if (std::abs(n - median) <= kOutlierFraction * median) {
      sum += n;
      ++result.samples_used;
    }
  }
  result.gravity_norm = sum / double(result.samples_used);
  if (result.forced) return result;

  const double g = result.gravity_norm;
  if (std::abs(g - 1.0) <= kTolerance) {
    result.unit = AccelUnit::kG;
  } else if (std::abs(g - kStandardGravityMs2) <= kTolerance * kStandardGravityMs2) {
    result.unit = AccelUnit::kMetersPerSecond2;
  } else {
    std::ostringstream s;
    s << where << ": cannot tell the IMU acceleration unit: the mean |accel| over " << result.samples_used
      << (&norms == &still ? " still" : "") << " samples is " << g
      << ", neither ~1 (g) nor ~9.81 (m/s2); set input.imu_accel_unit to g or m/s2";
    throw Error(s.str());
  }
  return result;
}

}  // namespace forestinv::io
