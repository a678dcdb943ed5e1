#include "forestinv/sim/imu_synth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>

#include "forestinv/core/error.hpp"
#include "forestinv/sim/platform_trajectory.hpp"

namespace forestinv::sim {
namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

// At rest in a tilted pose.
class StaticTrajectory final : public Trajectory {
 public:
  explicit StaticTrajectory(double duration_s) : duration_s_(duration_s) {
    pose_.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
    pose_.translation() = Eigen::Vector3d(1, 2, 3);
  }
  double DurationS() const override { return duration_s_; }
  BodyState StateAt(double /*t_s*/) const override {
    BodyState s;
    s.world_from_body = pose_;
    return s;
  }

 private:
  double duration_s_;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
};

config::ImuSimOptions NoiseFree() {
  config::ImuSimOptions o;
  o.gyro_noise_rad_s_sqrt_hz = o.accel_noise_m_s2_sqrt_hz = 0;
  o.gyro_bias_walk_rad_s2_sqrt_hz = o.accel_bias_walk_m_s3_sqrt_hz = 0;
  o.gyro_bias_initial_rad_s = o.accel_bias_initial_m_s2 = 0;
  return o;
}

double Std(const std::vector<double>& x) {
  double mean = 0, sq = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double v : x) sq += (v - mean) * (v - mean);
  return std::sqrt(sq / static_cast<double>(x.size() - 1));
}

TEST(ImuSynthTest, AtRestTheAccelerometerReadsGravityUp) {
  const StaticTrajectory still(2.0);
  const auto samples = SynthesizeImu(still, NoiseFree(), kStandardGravityMs2, 1, 1000);
  ASSERT_EQ(samples.size(), 401u);  // 0, 5 ms, …, 2 s at 200 Hz
  EXPECT_EQ(samples[0].stamp_ns, 1000);
  EXPECT_EQ(samples[400].stamp_ns, 1000 + 2'000'000'000);
  const Eigen::Matrix3d r = still.StateAt(0).world_from_body.linear();
  for (const ImuSample& s : samples) {
    EXPECT_NEAR(s.accel_m_s2.norm(), 9.80665, 1e-12);
    EXPECT_NEAR((r * s.accel_m_s2 - Eigen::Vector3d(0, 0, 9.80665)).norm(), 0, 1e-12);
    EXPECT_EQ(s.gyro_rad_s, Eigen::Vector3d::Zero());
  }
  EXPECT_NEAR(samples[0].accel_m_s2.norm() * AccelUnitScale("g"), 1.0, 1e-12);
  EXPECT_EQ(AccelUnitScale("m/s2"), 1.0);
  EXPECT_THROW(AccelUnitScale("ft/s2"), Error);
}

TEST(ImuSynthTest, WhiteNoiseHasTheDiscreteSigmaOfItsDensity) {
  config::ImuSimOptions o = NoiseFree();
  o.gyro_noise_rad_s_sqrt_hz = 1.7e-4;
  o.accel_noise_m_s2_sqrt_hz = 2.0e-3;
  const auto samples = SynthesizeImu(StaticTrajectory(100.0), o, kStandardGravityMs2, 9, 0);
  const Eigen::Vector3d gravity_body =
      StaticTrajectory(1).StateAt(0).world_from_body.linear().transpose() *
      Eigen::Vector3d(0, 0, kStandardGravityMs2);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> gyro, accel;
    for (const ImuSample& s : samples) {
      gyro.push_back(s.gyro_rad_s(axis));
      accel.push_back(s.accel_m_s2(axis) - gravity_body(axis));
    }
    // 20001 samples: the sample std is within ~0.5 % of the truth (1σ).
    EXPECT_NEAR(Std(gyro), 1.7e-4 * std::sqrt(200.0), 0.03 * 1.7e-4 * std::sqrt(200.0));
    EXPECT_NEAR(Std(accel), 2.0e-3 * std::sqrt(200.0), 0.03 * 2.0e-3 * std::sqrt(200.0));
  }
}

TEST(ImuSynthTest, BiasesStartSpreadAndRandomWalk) {
  // Initial bias spread over many seeds.
  config::ImuSimOptions o = NoiseFree();
  o.gyro_bias_initial_rad_s = 0.002;
  o.accel_bias_initial_m_s2 = 0.02;
  std::vector<double> gyro0, accel0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    std::vector<ImuBiasSample> truth;
    SynthesizeImu(StaticTrajectory(0.01), o, kStandardGravityMs2, seed, 0, &truth);
    for (int axis = 0; axis < 3; ++axis) {
      gyro0.push_back(truth[0].gyro_bias_rad_s(axis));
      accel0.push_back(truth[0].accel_bias_m_s2(axis));
    }
  }
  EXPECT_NEAR(Std(gyro0), 0.002, 0.1 * 0.002);
  EXPECT_NEAR(Std(accel0), 0.02, 0.1 * 0.02);

  // Random walk increments, and the readings carry exactly the true bias.
  o = NoiseFree();
  o.gyro_bias_walk_rad_s2_sqrt_hz = 2e-5;
  o.accel_bias_walk_m_s3_sqrt_hz = 3e-4;
  std::vector<ImuBiasSample> truth;
  const StaticTrajectory still(50.0);
  const auto samples = SynthesizeImu(still, o, kStandardGravityMs2, 4, 0, &truth);
  ASSERT_EQ(truth.size(), samples.size());
  const Eigen::Vector3d gravity_body = still.StateAt(0).world_from_body.linear().transpose() *
                                       Eigen::Vector3d(0, 0, kStandardGravityMs2);
  std::vector<double> gyro_steps, accel_steps;
  for (size_t k = 0; k < samples.size(); ++k) {
    EXPECT_NEAR((samples[k].gyro_rad_s - truth[k].gyro_bias_rad_s).norm(), 0, 1e-15);
    EXPECT_NEAR((samples[k].accel_m_s2 - gravity_body - truth[k].accel_bias_m_s2).norm(), 0, 1e-12);
    EXPECT_EQ(truth[k].stamp_ns, samples[k].stamp_ns);
    if (k == 0) continue;
    for (int axis = 0; axis < 3; ++axis) {
      gyro_steps.push_back(truth[k].gyro_bias_rad_s(axis) - truth[k - 1].gyro_bias_rad_s(axis));
      accel_steps.push_back(truth[k].accel_bias_m_s2(axis) - truth[k - 1].accel_bias_m_s2(axis));
    }
  }
  EXPECT_NEAR(Std(gyro_steps), 2e-5 * std::sqrt(0.005), 0.03 * 2e-5 * std::sqrt(0.005));
  EXPECT_NEAR(Std(accel_steps), 3e-4 * std::sqrt(0.005), 0.03 * 3e-4 * std::sqrt(0.005));
}

TEST(ImuSynthTest, DeterministicPerSeed) {
  const config::ImuSimOptions o;  // default noise and biases
  const StaticTrajectory still(1.0);
  const auto a = SynthesizeImu(still, o, kStandardGravityMs2, 5, 0);
  const auto b = SynthesizeImu(still, o, kStandardGravityMs2, 5, 0);
  const auto c = SynthesizeImu(still, o, kStandardGravityMs2, 6, 0);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].gyro_rad_s, b[k].gyro_rad_s);
    EXPECT_EQ(a[k].accel_m_s2, b[k].accel_m_s2);
  }
  EXPECT_NE(a[0].gyro_rad_s, c[0].gyro_rad_s);
  config::ImuSimOptions bad;
  bad.rate_hz = -1;
  EXPECT_THROW(SynthesizeImu(still, bad, kStandardGravityMs2, 5, 0), Error);
}

// Strapdown integration of the noise-free IMU (RK4 on attitude quaternion,
// velocity, position; each step spans two samples so the middle sample is
// the RK4 midpoint) from the true initial state.
struct Strapdown {
  Eigen::Quaterniond q;
  Eigen::Vector3d v, p;
};

Strapdown Rate(const Strapdown& x, const ImuSample& s, double g) {
  Strapdown d;
  const Eigen::Quaterniond omega(0, s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z());
  d.q.coeffs() = 0.5 * (x.q * omega).coeffs();
  d.v = x.q.toRotationMatrix() * s.accel_m_s2 + Eigen::Vector3d(0, 0, -g);
  d.p = x.v;
  return d;
}

Strapdown Add(const Strapdown& x, const Strapdown& d, double h) {
  Strapdown y;
  y.q.coeffs() = x.q.coeffs() + h * d.q.coeffs();
  y.v = x.v + h * d.v;
  y.p = x.p + h * d.p;
  return y;
}

struct IntegrationError {
  double position_m = 0, attitude_deg = 0;
};

IntegrationError IntegrateBack(const Trajectory& traj, double rate_hz) {
  config::ImuSimOptions o = NoiseFree();
  o.rate_hz = rate_hz;
  const double g = kStandardGravityMs2;
  const auto samples = SynthesizeImu(traj, o, g, 1, 0);
  const BodyState start = traj.StateAt(0);
  Strapdown x{Eigen::Quaterniond(start.world_from_body.linear()), start.velocity_world_m_s,
              start.world_from_body.translation()};
  IntegrationError worst;
  const double h = 2.0 / rate_hz;
  for (size_t k = 0; k + 2 < samples.size(); k += 2) {
    const Strapdown k1 = Rate(x, samples[k], g);
    const Strapdown k2 = Rate(Add(x, k1, h / 2), samples[k + 1], g);
    const Strapdown k3 = Rate(Add(x, k2, h / 2), samples[k + 1], g);
    const Strapdown k4 = Rate(Add(x, k3, h), samples[k + 2], g);
    x.q.coeffs() += h / 6 * (k1.q.coeffs() + 2 * k2.q.coeffs() + 2 * k3.q.coeffs() + k4.q.coeffs());
    x.q.normalize();
    x.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    x.p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
    const BodyState truth = traj.StateAt(static_cast<double>(samples[k + 2].stamp_ns) * 1e-9);
    worst.position_m =
        std::max(worst.position_m, (x.p - truth.world_from_body.translation()).norm());
    const Eigen::AngleAxisd error(truth.world_from_body.linear().transpose() *
                                  x.q.toRotationMatrix());
    worst.attitude_deg = std::max(worst.attitude_deg, std::abs(error.angle()) / kDeg);
  }
  return worst;
}

double Undulating(double x, double y) {
  return 0.4 * std::sin(0.35 * x + 0.2) + 0.3 * std::cos(0.25 * y) + 0.08 * x;
}

// The key property: the synthetic IMU is the derivative of the trajectory,
// so dead reckoning with it (no noise, no bias) retraces the trajectory.
TEST(ImuSynthTest, NoiseFreeImuIntegratesBackToTheTrajectory) {
  config::PlatformOptions vehicle;  // loop, 2° bumps at 1–3 Hz
  vehicle.duration_s = 60;
  const PlatformTrajectory vehicle_loop(vehicle, 25, 25, Undulating, 3);
  const IntegrationError v = IntegrateBack(vehicle_loop, 200);
  std::cout << "vehicle loop 60 s @200 Hz: max position error " << v.position_m * 100
            << " cm, max attitude error " << v.attitude_deg << " deg\n";
  EXPECT_LT(v.position_m, 0.01);
  EXPECT_LT(v.attitude_deg, 0.05);

  config::PlatformOptions walker;
  walker.kind = "backpack";
  walker.path = "lawnmower";
  walker.speed_m_s = 1.2;
  walker.duration_s = 60;
  const PlatformTrajectory backpack(walker, 25, 25, Undulating, 3);
  const IntegrationError b = IntegrateBack(backpack, 200);
  std::cout << "backpack lawnmower 60 s @200 Hz: max position error " << b.position_m * 100
            << " cm, max attitude error " << b.attitude_deg << " deg\n";
  EXPECT_LT(b.position_m, 0.01);
  EXPECT_LT(b.attitude_deg, 0.05);
}

}  // namespace
}  // namespace forestinv::sim
