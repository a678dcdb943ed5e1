#include "forestinv/sim/platform_trajectory.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::sim {
namespace {

constexpr double kDeg = 3.141592653589793 / 180.0;

config::PlatformOptions Options(const std::string& kind, const std::string& path,
                                double duration_s) {
  config::PlatformOptions o;
  o.kind = kind;
  o.path = path;
  o.duration_s = duration_s;
  return o;
}

double Flat(double /*x*/, double /*y*/) { return 0.0; }
double Hills(double x, double y) {
  return 0.4 * std::sin(0.35 * x + 0.2) + 0.3 * std::cos(0.25 * y) + 0.05 * x;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

// Fourth-order central difference of f at t.
template <class F>
auto Derivative(const F& f, double t, double h) {
  using Value = decltype(f(t));  // evaluated, not an Eigen expression of temporaries
  const Value d = ((f(t - 2 * h) - f(t + 2 * h)) + 8.0 * (f(t + h) - f(t - h))) / (12 * h);
  return d;
}

// Velocity, acceleration and body rate against finite differences of the
// pose: the property that lets a synthetic IMU integrate back to the path.
void ExpectConsistentDerivatives(const PlatformTrajectory& traj, const std::string& what) {
  const double h = 1e-4;
  auto position = [&](double t) -> Eigen::Vector3d {
    return traj.StateAt(t).world_from_body.translation();
  };
  auto velocity = [&](double t) -> Eigen::Vector3d { return traj.StateAt(t).velocity_world_m_s; };
  auto rotation = [&](double t) -> Eigen::Matrix3d {
    return traj.StateAt(t).world_from_body.linear();
  };
  double worst_v = 0, worst_a = 0, worst_w = 0;
  for (double t = 0.0; t <= traj.DurationS(); t += 0.0731) {
    const BodyState s = traj.StateAt(t);
    const Eigen::Vector3d v_fd = Derivative(position, t, h);
    const Eigen::Vector3d a_fd = Derivative(velocity, t, h);
    const Eigen::Vector3d w_fd =
        Vee(s.world_from_body.linear().transpose() * Derivative(rotation, t, h));
    worst_v = std::max(worst_v,
                       (v_fd - s.velocity_world_m_s).norm() / (s.velocity_world_m_s.norm() + 1e-3));
    worst_a =
        std::max(worst_a, (a_fd - s.accel_world_m_s2).norm() / (s.accel_world_m_s2.norm() + 1e-3));
    worst_w = std::max(worst_w, (w_fd - s.angular_velocity_body_rad_s).norm() /
                                    (s.angular_velocity_body_rad_s.norm() + 1e-3));
  }
  EXPECT_LT(worst_v, 1e-6) << what;
  EXPECT_LT(worst_a, 1e-6) << what;
  EXPECT_LT(worst_w, 1e-6) << what;
}

TEST(PlatformTrajectoryTest, DerivativesAreThoseOfThePose) {
  ExpectConsistentDerivatives(PlatformTrajectory(Options("vehicle", "loop", 60), 25, 25, Hills, 7),
                              "vehicle loop");
  auto backpack = Options("backpack", "lawnmower", 60);
  backpack.speed_m_s = 1.1;
  ExpectConsistentDerivatives(PlatformTrajectory(backpack, 25, 25, Hills, 7), "backpack lawnmower");
  ExpectConsistentDerivatives(
      PlatformTrajectory(Options("vehicle", "transect", 40), 25, 25, Hills, 7), "vehicle transect");
}

TEST(PlatformTrajectoryTest, StillStartIsExactlyStill) {
  for (const char* kind : {"vehicle", "backpack"}) {
    auto o = Options(kind, "loop", 30);
    o.still_start_s = 3.0;
    const PlatformTrajectory traj(o, 25, 25, Hills, 3);
    const BodyState first = traj.StateAt(0);
    for (double t = 0; t <= 3.0; t += 0.01) {
      const BodyState s = traj.StateAt(t);
      EXPECT_EQ(s.velocity_world_m_s, Eigen::Vector3d::Zero()) << kind << " " << t;
      EXPECT_EQ(s.accel_world_m_s2, Eigen::Vector3d::Zero());
      EXPECT_EQ(s.angular_velocity_body_rad_s, Eigen::Vector3d::Zero());
      EXPECT_EQ(s.world_from_body.matrix(), first.world_from_body.matrix());
    }
    EXPECT_GT(traj.StateAt(3.5).velocity_world_m_s.norm(), 0.0);
  }
}

TEST(PlatformTrajectoryTest, TravelsAtTheCommandedSpeedWithContinuousVelocity) {
  const PlatformTrajectory traj(Options("vehicle", "loop", 120), 25, 25, Hills, 1);
  const double cruise_start = traj.Motion().StartS() + traj.Motion().RampS();
  const double cruise_end = traj.DurationS() - traj.Motion().RampS();
  Eigen::Vector3d previous = traj.StateAt(0).velocity_world_m_s;
  double worst_jump = 0;
  for (double t = 0; t <= traj.DurationS(); t += 0.005) {
    const BodyState s = traj.StateAt(t);
    // Horizontal speed: speed_m_s is along the map, the slope adds a little.
    if (t > cruise_start && t < cruise_end) {
      EXPECT_NEAR(s.velocity_world_m_s.head<2>().norm(), 0.5, 0.5e-4) << t;
    }
    worst_jump = std::max(worst_jump, (s.velocity_world_m_s - previous).norm());
    previous = s.velocity_world_m_s;
  }
  // 5 ms steps: a velocity step would show; accelerations here are < 1 m/s².
  EXPECT_LT(worst_jump, 5e-3);
  EXPECT_NEAR(traj.StateAt(traj.DurationS()).velocity_world_m_s.norm(), 0.0, 1e-12);
}

TEST(PlatformTrajectoryTest, LoopClosesAndRepeatsTransectDoesNot) {
  auto o = Options("vehicle", "loop", 100);
  o.bump_amplitude_deg = 0;
  const PlatformTrajectory probe(o, 25, 25, Hills, 1);
  const double lap_m = probe.Path().LengthM();
  // Exactly one lap: ends where it started.
  o.duration_s = o.still_start_s + probe.Motion().RampS() + lap_m / o.speed_m_s;
  const PlatformTrajectory one_lap(o, 25, 25, Hills, 1);
  const BodyState start = one_lap.StateAt(0), end = one_lap.StateAt(one_lap.DurationS());
  EXPECT_NEAR((end.world_from_body.translation() - start.world_from_body.translation()).norm(), 0,
              1e-6);
  const auto polyline = one_lap.PathPolylineXY();
  EXPECT_EQ(polyline.front(), polyline.back());
  // 1.6 laps: the second lap retraces the first.
  o.duration_s = o.still_start_s + probe.Motion().RampS() + 1.6 * lap_m / o.speed_m_s;
  const PlatformTrajectory laps(o, 25, 25, Hills, 1);
  EXPECT_DOUBLE_EQ(laps.DurationS(), o.duration_s);
  for (double t = 10; t < 40; t += 3.1) {
    const BodyState a = laps.StateAt(t), b = laps.StateAt(t + lap_m / o.speed_m_s);
    EXPECT_NEAR((a.world_from_body.translation() - b.world_from_body.translation()).norm(), 0,
                1e-9);
    EXPECT_NEAR((a.velocity_world_m_s - b.velocity_world_m_s).norm(), 0, 1e-9);
  }

  const PlatformTrajectory transect(Options("vehicle", "transect", 180), 25, 25, Hills, 1);
  const double transect_m = transect.Path().LengthM();
  // Shorter than the time allows: it stops at the end of the path, early.
  EXPECT_LT(transect.DurationS(), 180.0);
  EXPECT_NEAR(transect.DurationS(), 2.0 + transect.Motion().RampS() + transect_m / 0.5, 1e-9);
  const BodyState t_start = transect.StateAt(0), t_end = transect.StateAt(transect.DurationS());
  EXPECT_GT((t_end.world_from_body.translation() - t_start.world_from_body.translation())
                .head<2>()
                .norm(),
            30.0);
  EXPECT_NEAR((t_end.world_from_body.translation().head<2>() -
               transect.Path().xy_of_s.Evaluate(transect_m).value)
                  .norm(),
              0, 1e-9);
  // Longer than the time allows: it ends, at rest, at duration_s.
  const PlatformTrajectory mower(Options("vehicle", "lawnmower", 60), 25, 25, Hills, 1);
  EXPECT_DOUBLE_EQ(mower.DurationS(), 60.0);
  EXPECT_LT(mower.Motion().DistanceM(), mower.Path().LengthM());
  EXPECT_EQ(mower.StateAt(60.0).velocity_world_m_s.norm(), 0.0);
}

// On a 20° slope: the IMU stays sensor_height_m above the ground, the body z
// axis is the ground normal, and the pitch is the slope along the heading.
TEST(PlatformTrajectoryTest, VehicleFollowsA20DegreeSlope) {
  const double grade = std::tan(20 * kDeg);
  auto slope = [&](double x, double /*y*/) { return grade * x; };
  const Eigen::Vector3d normal = Eigen::Vector3d(-grade, 0, 1).normalized();
  for (const char* path : {"transect", "lawnmower"}) {
    auto o = Options("vehicle", path, 300);
    o.bump_amplitude_deg = 0;
    const PlatformTrajectory traj(o, 25, 25, slope, 5);
    // The ground is low-passed along the path (σ = 0.25 m), which shifts a
    // quantity f by ≈ σ²/2·d²f/ds² where the path bends: for the height
    // tan20°·κ, 4 mm in the lawnmower's 2.8 m U-turns, < 1 mm on the gently
    // bending (20 m) transect; the attitude follows the heading likewise
    // (~0.02° on the transect).
    const bool transect = std::string(path) == "transect";
    const double height_tol = transect ? 1e-3 : 5e-3;
    const double angle_tol = transect ? 0.05 * kDeg : 0.15 * kDeg;
    double uphill_pitch = -1, downhill_pitch = 1;
    for (double t = 0; t <= traj.DurationS(); t += 0.25) {
      const BodyState s = traj.StateAt(t);
      const Eigen::Vector3d p = s.world_from_body.translation();
      const Eigen::Matrix3d r = s.world_from_body.linear();
      EXPECT_NEAR(p.z() - slope(p.x(), p.y()), 0.8, height_tol) << path << " " << t;
      EXPECT_LT(std::acos(std::min(1.0, r.col(2).dot(normal))), angle_tol) << path << " " << t;
      const Eigen::Vector2d heading = r.col(0).head<2>().normalized();
      const double pitch = std::asin(r(2, 0));
      EXPECT_NEAR(pitch, std::atan(grade * heading.x()), angle_tol) << path << " " << t;
      if (heading.x() > 0.99) uphill_pitch = std::max(uphill_pitch, pitch);
      if (heading.x() < -0.99) downhill_pitch = std::min(downhill_pitch, pitch);
    }
    EXPECT_NEAR(uphill_pitch, 20 * kDeg, 0.2 * kDeg) << path;
    if (std::string(path) == "lawnmower") {
      EXPECT_NEAR(downhill_pitch, -20 * kDeg, 0.2 * kDeg);
    }
  }
}

TEST(PlatformTrajectoryTest, VehicleBumpsAreBoundedAt1To3Hz) {
  const PlatformTrajectory traj(Options("vehicle", "loop", 120), 25, 25, Flat, 11);
  const double amplitude = 2 * kDeg;
  double peak_tilt = 0, peak_rate = 0;
  for (double t = 0; t <= traj.DurationS(); t += 0.01) {
    const BodyState s = traj.StateAt(t);
    const Eigen::Vector3d up = s.world_from_body.linear().col(2);
    peak_tilt = std::max(peak_tilt, std::acos(std::min(1.0, up.z())));
    peak_rate = std::max(peak_rate, s.angular_velocity_body_rad_s.head<2>().norm());
  }
  // Pitch and roll each stay within the amplitude (the tilt within √2 of it)
  // and reach a good part of it; rates fit oscillations between 1 and 3 Hz.
  EXPECT_LT(peak_tilt, std::sqrt(2.0) * amplitude);
  EXPECT_GT(peak_tilt, 0.5 * amplitude);
  EXPECT_LT(peak_rate, std::sqrt(2.0) * 2 * 3.141592653589793 * 3.0 * amplitude * 1.01);
  EXPECT_GT(peak_rate, 2 * 3.141592653589793 * 1.0 * amplitude * 0.5);
}

TEST(PlatformTrajectoryTest, BackpackIsCarriedUprightAndBobsAtTheStepFrequency) {
  auto o = Options("backpack", "loop", 60);
  o.speed_m_s = 1.0;
  o.bob_amplitude_m = 0.03;
  o.step_frequency_hz = 1.8;
  const PlatformTrajectory traj(o, 25, 25, Flat, 2);
  EXPECT_DOUBLE_EQ(traj.SensorHeightM(), 1.7);  // 0.8 m is no backpack height
  const double cruise_start = traj.Motion().StartS() + traj.Motion().RampS();
  const double cruise_end = traj.DurationS() - traj.Motion().RampS();
  double peak_bob = 0, peak_tilt = 0;
  int upward_crossings = 0;
  double previous = 0;
  for (double t = cruise_start; t < cruise_end; t += 0.002) {
    const BodyState s = traj.StateAt(t);
    const double bob = s.world_from_body.translation().z() - 1.7;
    peak_bob = std::max(peak_bob, std::abs(bob));
    if (t > cruise_start && previous < 0 && bob >= 0) ++upward_crossings;
    previous = bob;
    peak_tilt = std::max(peak_tilt, std::acos(s.world_from_body.linear()(2, 2)));
  }
  EXPECT_NEAR(peak_bob, 0.03, 1e-4);
  EXPECT_NEAR(upward_crossings, 1.8 * (cruise_end - cruise_start), 1.5);
  EXPECT_LT(peak_tilt, std::hypot(1.0, 1.5) * kDeg + 1e-9);
  EXPECT_GT(peak_tilt, 1.0 * kDeg);
  o.sensor_height_m = 1.45;
  EXPECT_DOUBLE_EQ(PlatformTrajectory(o, 25, 25, Flat, 2).SensorHeightM(), 1.45);
}

TEST(PlatformTrajectoryTest, SameSeedSameMotionOtherSeedOtherBumps) {
  const auto o = Options("vehicle", "loop", 40);
  const PlatformTrajectory a(o, 25, 25, Hills, 42), b(o, 25, 25, Hills, 42),
      c(o, 25, 25, Hills, 43);
  double difference = 0;
  for (double t = 0; t < 40; t += 0.77) {
    EXPECT_EQ(a.StateAt(t).world_from_body.matrix(), b.StateAt(t).world_from_body.matrix());
    EXPECT_EQ(a.StateAt(t).angular_velocity_body_rad_s, b.StateAt(t).angular_velocity_body_rad_s);
    difference +=
        (a.StateAt(t).world_from_body.linear() - c.StateAt(t).world_from_body.linear()).norm();
  }
  EXPECT_GT(difference, 1e-3);
}

TEST(PlatformTrajectoryTest, ExposesThePathAndRejectsBadOptions) {
  const auto o = Options("vehicle", "lawnmower", 100);
  const auto traj = MakePlatformTrajectory(o, 30, 20, Flat, 1);
  EXPECT_DOUBLE_EQ(traj->DurationS(), 100.0);
  const auto path = PlatformPathXY(o, 30, 20);
  EXPECT_EQ(path, PlatformTrajectory(o, 30, 20, Flat, 1).PathPolylineXY());
  EXPECT_GT(path.size(), 100u);

  auto expect_error = [](config::PlatformOptions bad, const std::string& key, double plot_m) {
    try {
      MakePlatformTrajectory(bad, plot_m, plot_m, Flat, 1);
      ADD_FAILURE() << "no error for " << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  auto bad = o;
  bad.speed_m_s = 0;
  expect_error(bad, "platform.speed_m_s", 25);
  bad = o;
  bad.kind = "drone";
  expect_error(bad, "platform.kind", 25);
  bad = o;
  bad.path_inset_m = 20;
  expect_error(bad, "platform.path_inset_m", 25);
}

}  // namespace
}  // namespace forestinv::sim
