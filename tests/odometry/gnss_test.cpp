// GNSS in the back-end on hand-made cases with known truth: fixes attached to
// keyframes with the antenna lever arm, fixes dropped for cause, the
// georeference recovered through noise and multipath outliers, refused when
// the fixes do not span enough path, LiDAR-only (unlevelled) alignment, and
// fixes in the pose graph pulling a drifting odometry back.
#include "forestinv/odometry/gnss.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "forestinv/odometry/back_end.hpp"

namespace forestinv::odometry {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Geodetic kOrigin{47.3769, 8.5417, 410.0};

Eigen::Isometry3d Pose(const Eigen::Vector3d& t, double yaw) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = t;
  return p;
}

// A 40 × 20 m rectangle driven at 1 m/s, a pose every 0.1 s (map frame).
std::vector<io::StampedPose> Rectangle() {
  std::vector<io::StampedPose> out;
  const Eigen::Vector2d corners[] = {{0, 0}, {40, 0}, {40, 20}, {0, 20}, {0, 0}};
  int64_t stamp = 1'000'000'000;
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d a = corners[side], b = corners[side + 1];
    const double length = (b - a).norm();
    const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
    for (double s = 0; s < length; s += 0.1) {
      const Eigen::Vector2d p = a + (b - a) * (s / length);
      out.push_back({stamp, Pose(Eigen::Vector3d(p.x(), p.y(), 0.2 * std::sin(0.1 * s)), yaw)});
      stamp += 100'000'000;
    }
  }
  return out;
}

struct Keyframes {
  std::vector<int64_t> stamps;
  std::vector<Eigen::Isometry3d> poses;
};
Keyframes EveryTenth(const std::vector<io::StampedPose>& trajectory) {
  Keyframes k;
  for (size_t i = 0; i < trajectory.size(); i += 10) {
    k.stamps.push_back(trajectory[i].stamp_ns);
    k.poses.push_back(trajectory[i].world_from_body);
  }
  return k;
}

// 5 Hz fixes of the antenna (0.2 m forward, 1 m up) under enu_from_map,
// with white noise and, every 50th fix, a 40 m multipath jump.
std::vector<GnssFix> Fixes(const std::vector<io::StampedPose>& trajectory, const Eigen::Isometry3d& enu_from_map,
                           double noise_m, bool outliers) {
  const LocalTangentFrame frame(kOrigin);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<GnssFix> fixes;
  for (size_t i = 0; i < trajectory.size(); i += 2) {
    Eigen::Vector3d enu = enu_from_map * (trajectory[i].world_from_body * Eigen::Vector3d(0.2, 0, 1.0));
    enu += noise_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    if (outliers && fixes.size() % 50 == 25) enu.x() += 40.0;
    const Geodetic g = frame.GeodeticFromEnu(enu);
    GnssFix f;
    f.stamp_ns = trajectory[i].stamp_ns;
    f.latitude_deg = g.latitude_deg;
    f.longitude_deg = g.longitude_deg;
    f.altitude_m = g.altitude_m;
    f.position_variance_m2 = Eigen::Vector3d::Constant(noise_m * noise_m);
    fixes.push_back(f);
  }
  return fixes;
}

config::OdometryOptions Options() {
  config::OdometryOptions o;
  o.gnss_antenna_in_body_m = {0.2, 0, 1.0};
  return o;
}

TEST(GnssObservations, AttachFixesToTheNearestKeyframeWithTheLeverArm) {
  auto trajectory = Rectangle();
  trajectory.resize(30);
  const Keyframes k = EveryTenth(trajectory);  // stamps 1.0, 2.0, 3.0 s
  std::vector<GnssFix> fixes(6);
  const LocalTangentFrame frame(kOrigin);
  const Geodetic here = frame.GeodeticFromEnu(Eigen::Vector3d(1, 2, 3));
  for (auto& f : fixes) {
    f.latitude_deg = here.latitude_deg;
    f.longitude_deg = here.longitude_deg;
    f.altitude_m = here.altitude_m;
    f.position_variance_m2 = Eigen::Vector3d(0.01, 0.04, 4.0);
  }
  fixes[0].stamp_ns = 1'650'000'000;  // nearest keyframe 1 (2.0 s)
  fixes[1].stamp_ns = 2'400'000'000;  // nearest keyframe 1
  fixes[2].stamp_ns = 3'850'000'000;  // after the trajectory (ends at 3.9 s)... kept
  fixes[3].stamp_ns = 500'000'000;    // before the trajectory: dropped
  fixes[4].stamp_ns = 2'000'000'000;
  fixes[4].status = -1;  // no fix: dropped
  fixes[5].stamp_ns = 2'000'000'000;
  fixes[5].position_variance_m2 = Eigen::Vector3d(1e4, 1e4, 1e4);  // 100 m: dropped
  const GnssObservations g = MakeGnssObservations(fixes, trajectory, k.stamps, k.poses, Options());
  EXPECT_EQ(g.fixes, 6u);
  EXPECT_EQ(g.dropped_outside, 1u);
  EXPECT_EQ(g.dropped_no_fix, 1u);
  EXPECT_EQ(g.dropped_sigma, 1u);
  ASSERT_EQ(g.observations.size(), 3u);
  ASSERT_TRUE(g.has_origin);
  EXPECT_NEAR(g.origin.latitude_deg, here.latitude_deg, 1e-12);  // the first usable fix
  EXPECT_EQ(g.observations[0].keyframe, 1u);
  EXPECT_EQ(g.observations[1].keyframe, 1u);
  EXPECT_EQ(g.observations[2].keyframe, 2u);
  // Driving along x at 1 m/s: at 1.65 s the body is 0.65 m behind keyframe 1
  // (at x = 1.0 m), the antenna 0.2 m ahead of it and 1 m up.
  const Eigen::Vector3d a = g.observations[0].antenna_in_keyframe;
  EXPECT_NEAR(a.x(), -0.15, 0.01);
  EXPECT_NEAR(a.y(), 0.0, 1e-9);
  EXPECT_NEAR(a.z(), 1.0, 0.01);
  // σ from the covariance, floored at gnss_min_sigma_m = 0.3.
  EXPECT_NEAR(g.observations[0].sigma_m.x(), 0.3, 1e-12);
  EXPECT_NEAR(g.observations[0].sigma_m.y(), 0.3, 1e-12);
  EXPECT_NEAR(g.observations[0].sigma_m.z(), 2.0, 1e-12);
  EXPECT_LT(g.observations[0].enu_m.norm(), 1e-6);  // the origin fix itself
}

TEST(AlignToGnss, RecoversTheGeoreferenceThroughNoiseAndMultipath) {
  const auto trajectory = Rectangle();
  const Keyframes k = EveryTenth(trajectory);
  const Eigen::Isometry3d truth = Pose(Eigen::Vector3d(-35, 120, -4), 127 * kDeg);
  const auto fixes = Fixes(trajectory, truth, 1.0, /*outliers=*/true);
  const config::OdometryOptions o = Options();
  const GnssObservations g = MakeGnssObservations(fixes, trajectory, k.stamps, k.poses, o);
  const GnssAlignment a = AlignToGnss(g.observations, k.poses, /*levelled=*/true, o);
  ASSERT_TRUE(a.valid) << a.why_not;
  // The ENU frame's origin is the first fix, so compare map points' ENU places.
  const LocalTangentFrame frame(kOrigin), fitted_frame(g.origin);
  double worst = 0;
  for (const auto& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(40, 20, 0), Eigen::Vector3d(20, 10, 5)}) {
    const Eigen::Vector3d true_enu = truth * p;
    const Eigen::Vector3d fitted_enu = frame.EnuFromGeodetic(fitted_frame.GeodeticFromEnu(a.enu_from_map * p));
    worst = std::max(worst, (true_enu - fitted_enu).norm());
  }
  // 600 fixes of 1 m noise: ~0.05 m; the 12 jumps of 40 m would pull a plain
  // least-squares fit by 12·40/600 = 0.8 m east.
  EXPECT_LT(worst, 0.3);
  const double yaw = std::atan2(a.enu_from_map.linear()(1, 0), a.enu_from_map.linear()(0, 0));
  EXPECT_NEAR(yaw, 127 * kDeg, 0.5 * kDeg);
  EXPECT_GE(a.outliers, 12u);  // the jumps, and a few 3-sigma noise draws
  EXPECT_LE(a.outliers, 22u);
  EXPECT_NEAR(a.rms_horizontal_m, std::sqrt(2.0), 0.25);
  EXPECT_NEAR(a.extent_m, std::hypot(40.0, 20.0), 1.0);
}

TEST(AlignToGnss, RefusesFixesThatSpanTooLittlePath) {
  auto trajectory = Rectangle();
  trajectory.resize(60);  // 6 m of path
  const Keyframes k = EveryTenth(trajectory);
  const auto fixes = Fixes(trajectory, Pose(Eigen::Vector3d::Zero(), 0.3), 0.5, false);
  const config::OdometryOptions o = Options();
  const GnssObservations g = MakeGnssObservations(fixes, trajectory, k.stamps, k.poses, o);
  const GnssAlignment a = AlignToGnss(g.observations, k.poses, true, o);
  EXPECT_FALSE(a.valid);
  EXPECT_NE(a.why_not.find("gnss_min_extent_m"), std::string::npos) << a.why_not;
  EXPECT_FALSE(AlignToGnss({}, k.poses, true, o).valid);
}

TEST(AlignToGnss, LidarOnlyFindsTheFullRotation) {
  const auto trajectory = Rectangle();
  const Keyframes k = EveryTenth(trajectory);
  // An unlevelled map frame: tilted 8° about x and 5° about y.
  Eigen::Isometry3d truth = Pose(Eigen::Vector3d(10, -20, 3), -60 * kDeg);
  truth.linear() = truth.linear() * Eigen::AngleAxisd(8 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                   Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto fixes = Fixes(trajectory, truth, 0.1, false);
  const config::OdometryOptions o = Options();
  const GnssObservations g = MakeGnssObservations(fixes, trajectory, k.stamps, k.poses, o);
  const GnssAlignment a = AlignToGnss(g.observations, k.poses, /*levelled=*/false, o);
  ASSERT_TRUE(a.valid) << a.why_not;
  const Eigen::AngleAxisd error(truth.linear().transpose() * a.enu_from_map.linear());
  EXPECT_LT(error.angle(), 0.3 * kDeg);
  const GnssAlignment yaw_only = AlignToGnss(g.observations, k.poses, /*levelled=*/true, o);
  EXPECT_GT(yaw_only.rms_vertical_m, 3 * a.rms_vertical_m);  // a tilt it cannot represent
}

TEST(OptimiseKeyframes, FixesInTheGraphPullADriftingOdometryBack) {
  // The truth is the rectangle; the odometry's heading drifts by 0.05° per
  // metre (6° over the lap).
  const auto truth = Rectangle();
  std::vector<io::StampedPose> drifted = truth;
  for (size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Isometry3d step = truth[i - 1].world_from_body.inverse() * truth[i].world_from_body;
    drifted[i].world_from_body = drifted[i - 1].world_from_body * step *
                                 Pose(Eigen::Vector3d::Zero(), 0.05 * kDeg * step.translation().norm());
  }
  const Keyframes k = EveryTenth(drifted);
  KeyframeClouds clouds;
  for (size_t i = 0; i < k.poses.size(); ++i) clouds.Add(k.stamps[i], k.poses[i], {});
  const Eigen::Isometry3d enu_from_map = Pose(Eigen::Vector3d(5, 5, 0), 30 * kDeg);
  const auto fixes = Fixes(truth, enu_from_map, 0.3, false);
  config::OdometryOptions o = Options();
  o.loop_closure = false;
  const GnssObservations g = MakeGnssObservations(fixes, drifted, k.stamps, k.poses, o);
  auto error_of = [&](const std::vector<Eigen::Isometry3d>& poses, const Eigen::Isometry3d& georef) {
    const LocalTangentFrame frame(kOrigin), fitted(g.origin);
    double sum = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d t = enu_from_map * truth[10 * i].world_from_body.translation();
      const Eigen::Vector3d e = frame.EnuFromGeodetic(fitted.GeodeticFromEnu(georef * poses[i].translation()));
      sum += (t - e).head<2>().squaredNorm();
    }
    return std::sqrt(sum / static_cast<double>(poses.size()));
  };
  std::vector<Eigen::Isometry3d> aligned_only, in_graph;
  const BackEndResult a = OptimiseKeyframes(clouds, o, true, &aligned_only, &g.observations);
  o.gnss_in_graph = true;
  // Unscaled: these fixes' errors are independent (the default ×10 is for a
  // receiver's correlated errors, and leaves this drift to the odometry).
  o.gnss_graph_sigma_scale = 1.0;
  const BackEndResult b = OptimiseKeyframes(clouds, o, true, &in_graph, &g.observations);
  ASSERT_TRUE(a.georeference.valid);
  ASSERT_TRUE(b.georeference.valid);
  EXPECT_FALSE(a.gnss_in_graph);
  EXPECT_TRUE(a.graph.poses.empty());  // alignment only: the keyframes stay
  EXPECT_TRUE(b.gnss_in_graph);
  const double before = error_of(aligned_only, a.georeference.enu_from_map);
  const double after = error_of(in_graph, b.georeference.enu_from_map);
  std::printf("drifting odometry, georeferenced keyframes: %.3f m RMS aligned only, %.3f m with fixes in the graph\n",
              before, after);
  EXPECT_GT(before, 0.5);
  EXPECT_LT(after, 0.5 * before);
}

}  // namespace
}  // namespace forestinv::odometry
