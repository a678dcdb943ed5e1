// Synthetic GNSS fixes: timing, the antenna's lever arm, the error statistics
// of the white noise and Gauss–Markov bias, and the reported covariance.
#include "forestinv/sim/gnss_synth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/core/geodesy.hpp"

namespace forestinv::sim {
namespace {

// Driving east at 1 m/s, heading north-east (yaw 45°), level.
class StraightTrajectory final : public Trajectory {
 public:
  explicit StraightTrajectory(double duration_s) : duration_s_(duration_s) {}
  double DurationS() const override { return duration_s_; }
  BodyState StateAt(double t_s) const override {
    BodyState s;
    s.world_from_body.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.world_from_body.translation() = Eigen::Vector3d(t_s, 0, 2);
    return s;
  }

 private:
  double duration_s_;
};

config::GnssSimOptions Options() {
  config::GnssSimOptions o;
  o.enabled = true;
  o.rate_hz = 10;
  o.origin_latitude_deg = -41.3;
  o.origin_longitude_deg = 174.8;
  o.origin_altitude_m = 20;
  o.antenna_in_body_m = {1, 0, 0.5};
  return o;
}

TEST(SynthesizeGnss, NoiseFreeFixesAreTheAntennasTruePosition) {
  config::GnssSimOptions o = Options();
  o.horizontal_noise_m = o.vertical_noise_m = o.horizontal_bias_m = o.vertical_bias_m = 0;
  const StraightTrajectory trajectory(10.0);
  const auto fixes = SynthesizeGnss(trajectory, o, 7, 1'000'000'000);
  ASSERT_EQ(fixes.size(), 101u);  // t = 0, 0.1, ..., 10 s
  EXPECT_EQ(fixes[3].stamp_ns, 1'300'000'000);
  const LocalTangentFrame frame({o.origin_latitude_deg, o.origin_longitude_deg, o.origin_altitude_m});
  for (const size_t i : {size_t{0}, size_t{50}, size_t{100}}) {
    const Eigen::Vector3d enu = frame.EnuFromGeodetic({fixes[i].latitude_deg, fixes[i].longitude_deg, fixes[i].altitude_m});
    const double t = 0.1 * static_cast<double>(i);
    // The antenna 1 m ahead along the 45° heading and 0.5 m above the body.
    const Eigen::Vector3d truth(t + std::sqrt(0.5), std::sqrt(0.5), 2.5);
    EXPECT_LT((enu - truth).norm(), 1e-6) << i;
    EXPECT_EQ(fixes[i].status, 0);
  }
}

TEST(SynthesizeGnss, ErrorsHaveTheConfiguredSpreadAndCorrelation) {
  config::GnssSimOptions o = Options();
  o.horizontal_noise_m = 0.5;
  o.vertical_noise_m = 1.0;
  o.horizontal_bias_m = 1.0;
  o.vertical_bias_m = 2.0;
  o.bias_time_constant_s = 5.0;
  const StraightTrajectory trajectory(2000.0);  // 400 correlation times
  const auto fixes = SynthesizeGnss(trajectory, o, 11, 1);
  const LocalTangentFrame frame({o.origin_latitude_deg, o.origin_longitude_deg, o.origin_altitude_m});
  std::vector<Eigen::Vector3d> error;
  for (size_t i = 0; i < fixes.size(); ++i) {
    const double t = 0.1 * static_cast<double>(i);
    const Eigen::Vector3d truth(t + std::sqrt(0.5), std::sqrt(0.5), 2.5);
    error.push_back(frame.EnuFromGeodetic({fixes[i].latitude_deg, fixes[i].longitude_deg, fixes[i].altitude_m}) - truth);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), square = Eigen::Vector3d::Zero();
  for (const auto& e : error) {
    mean += e;
    square += e.cwiseAbs2();
  }
  mean /= static_cast<double>(error.size());
  const Eigen::Vector3d sd = (square / static_cast<double>(error.size()) - mean.cwiseAbs2()).cwiseSqrt();
  // Total 1-sigma √(noise² + bias²): 1.118 m horizontally, 2.236 m up (±10 %).
  EXPECT_NEAR(sd.x(), std::sqrt(1.25), 0.11);
  EXPECT_NEAR(sd.y(), std::sqrt(1.25), 0.11);
  EXPECT_NEAR(sd.z(), std::sqrt(5.0), 0.22);
  EXPECT_LT(mean.head<2>().norm(), 0.3);
  // Successive errors share the bias: their correlation at lag 0.1 s is
  // bias² e^(−0.1/5) / total² = 0.78 horizontally; at lag 20 s (4 τ), ~0.01.
  auto correlation = [&](size_t lag) {
    double num = 0, den = 0;
    for (size_t i = 0; i + lag < error.size(); ++i) {
      num += (error[i].x() - mean.x()) * (error[i + lag].x() - mean.x());
      den += (error[i].x() - mean.x()) * (error[i].x() - mean.x());
    }
    return num / den;
  };
  EXPECT_NEAR(correlation(1), 0.8 * std::exp(-0.02), 0.06);
  EXPECT_NEAR(correlation(200), 0.0, 0.1);
  EXPECT_NEAR(fixes[0].position_variance_m2.x(), 1.25, 1e-12);
  EXPECT_NEAR(fixes[0].position_variance_m2.z(), 5.0, 1e-12);
}

TEST(SynthesizeGnss, SameSeedSameFixesAndBadOptionsNamed) {
  const StraightTrajectory trajectory(5.0);
  const auto a = SynthesizeGnss(trajectory, Options(), 3, 1);
  const auto b = SynthesizeGnss(trajectory, Options(), 3, 1);
  const auto c = SynthesizeGnss(trajectory, Options(), 4, 1);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a[10].latitude_deg, b[10].latitude_deg);
  EXPECT_NE(a[10].latitude_deg, c[10].latitude_deg);
  config::GnssSimOptions bad = Options();
  bad.rate_hz = 0;
  try {
    SynthesizeGnss(trajectory, bad, 3, 1);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gnss.rate_hz"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::sim
