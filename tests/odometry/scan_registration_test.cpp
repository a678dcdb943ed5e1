// Scan-to-map registration on synthetic geometry with a known answer: a scan
// of a walled yard seen from a displaced, turned pose is registered back to
// the truth from a wrong prior; an open plane leaves the horizontal
// translation unobserved, which the degeneracy measure shows.
#include "forestinv/odometry/scan_registration.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "forestinv/odometry/so3.hpp"

namespace forestinv::odometry {
namespace {

// Points on the ground and on three walls of a 20 × 20 m yard, plus a few
// vertical cylinders (stems), with 5 mm noise.
std::vector<Eigen::Vector3d> Yard(uint32_t seed, bool walls, size_t n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10, 10), h(0, 4), a(0, 2 * M_PI);
  std::normal_distribution<double> noise(0, 0.005);
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < n; ++i) {
    const int kind = walls ? static_cast<int>(i % 5) : 0;
    Eigen::Vector3d p;
    if (kind == 0) p = Eigen::Vector3d(u(rng), u(rng), 0);
    if (kind == 1) p = Eigen::Vector3d(10, u(rng), h(rng));
    if (kind == 2) p = Eigen::Vector3d(u(rng), 10, h(rng));
    if (kind == 3) p = Eigen::Vector3d(-10, u(rng), h(rng));
    if (kind == 4) {
      const double t = a(rng);
      p = Eigen::Vector3d(3 + 0.2 * std::cos(t), -4 + 0.2 * std::sin(t), h(rng));
    }
    out.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

IkdTree MapOf(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3f> f;
  for (const auto& p : points) f.push_back(p.cast<float>());
  IkdTree tree;
  tree.Build(f);
  return tree;
}

NavState TruePose() {
  NavState x;
  x.world_from_body = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  x.position_m = Eigen::Vector3d(1.0, -0.5, 0.8);
  return x;
}

// The scan: other points of the same surfaces, in the body frame of `truth`.
std::vector<Eigen::Vector3d> ScanOf(const std::vector<Eigen::Vector3d>& world, const NavState& truth) {
  std::vector<Eigen::Vector3d> body;
  for (const auto& w : world) body.push_back(truth.world_from_body.transpose() * (w - truth.position_m));
  return body;
}

Covariance15 LoosePrior() {
  Covariance15 p = Covariance15::Identity() * 1e-4;
  p.block<3, 3>(kPos, kPos) *= 100;   // 10 cm
  p.block<3, 3>(kRot, kRot) *= 1;     // 0.6°
  return p;
}

TEST(FitPlane, RecoversAKnownPlane) {
  const Eigen::Vector3d n = Eigen::Vector3d(1, 2, 2).normalized();
  std::vector<IkdNeighbour> pts;
  for (const auto& uv : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 1),
                         Eigen::Vector2d(0.5, 0.3)}) {
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    pts.push_back({(2.0 * n + uv.x() * e1 + uv.y() * e2).cast<float>(), 0, 0});
  }
  Plane plane;
  ASSERT_TRUE(FitPlane(pts, &plane));
  EXPECT_NEAR(std::abs(plane.normal.dot(n)), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(plane.offset), 2.0, 1e-5);
  EXPECT_LT(plane.thickness_m, 1e-5);
  std::vector<IkdNeighbour> line;
  for (int i = 0; i < 5; ++i) line.push_back({Eigen::Vector3f(float(i), 0, 0), 0, 0});
  EXPECT_FALSE(FitPlane(line, &plane));
}

// A ring of a spinning LiDAR on flat ground, 10 m out: four returns 0.35 m
// apart lie within 1.4 cm of their chord, so with a centimetre of range noise
// the fitted normal may turn anywhere about the arc, and the thickness gate
// would still pass it; the spread does not. A square patch is as
// two-dimensional as it gets.
TEST(FitPlane, SpreadTellsAStringOfPointsFromAPatch) {
  std::vector<IkdNeighbour> arc;
  for (int i = 0; i < 4; ++i) {
    const double a = 0.035 * i;
    arc.push_back({Eigen::Vector3f(float(10 * std::cos(a)), float(10 * std::sin(a)), 0), 0, 0});
  }
  Plane plane;
  ASSERT_TRUE(FitPlane(arc, &plane));
  EXPECT_LT(plane.thickness_m, config::OdometryOptions().plane_max_thickness_m);
  EXPECT_LT(plane.spread, 0.02);
  EXPECT_LT(plane.spread, 0.1);  // the spinning-LiDAR presets' plane_min_spread
  std::vector<IkdNeighbour> patch;
  for (const auto& xy : {Eigen::Vector2f(0, 0), Eigen::Vector2f(0.05f, 0), Eigen::Vector2f(0, 0.05f),
                         Eigen::Vector2f(0.05f, 0.05f)}) {
    patch.push_back({Eigen::Vector3f(xy.x(), xy.y(), 1.0f), 0, 0});
  }
  ASSERT_TRUE(FitPlane(patch, &plane));
  EXPECT_NEAR(plane.spread, 1.0, 1e-3);
}

// FitPlane's own eigen solver against Eigen's iterative one, on four-point
// neighbourhoods of every shape registration meets: flat patches with
// millimetre noise, thick blobs, strings of points, a nearly isotropic cloud.
TEST(FitPlane, AgreesWithEigensSolver) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  int compared = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int shape = trial % 4;
    const Eigen::Vector3d centre(20 * u(rng), 20 * u(rng), 3 * u(rng));
    const Eigen::Matrix3d turn = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const Eigen::Vector3d scale = shape == 0   ? Eigen::Vector3d(0.05, 0.04, 0.001 * u(rng))
                                  : shape == 1 ? Eigen::Vector3d(0.05, 0.03, 0.02)
                                  : shape == 2 ? Eigen::Vector3d(0.2, 0.002 * u(rng), 0.001 * u(rng))
                                               : Eigen::Vector3d(0.05, 0.05, 0.049);
    std::vector<IkdNeighbour> pts;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d local(scale.x() * g(rng), scale.y() * g(rng), scale.z() * g(rng));
      pts.push_back({(centre + turn * local).cast<float>(), 0, 0});
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p.point.cast<double>() / 4.0;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) scatter += (p.point.cast<double>() - mean) * (p.point.cast<double>() - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d l = eig.eigenvalues();
    Plane plane;
    const bool found = FitPlane(pts, &plane);
    if (!(l(1) > 1e-10 * std::max(1.0, l(2)))) {
      EXPECT_FALSE(found);
      continue;
    }
    ASSERT_TRUE(found) << "trial " << trial;
    EXPECT_NEAR(plane.spread, std::sqrt(l(1) / l(2)), 1e-6) << "trial " << trial;
    // The normal is defined where the smallest spread stands apart from the next.
    if (l(1) - l(0) > 1e-3 * l(2)) {
      EXPECT_GT(std::abs(plane.normal.dot(eig.eigenvectors().col(0))), 1 - 1e-9) << "trial " << trial;
      ++compared;
    }
  }
  EXPECT_GT(compared, 14000);
}

TEST(RegisterScan, ConvergesToTheTruePoseFromAWrongPrior) {
  const NavState truth = TruePose();
  const IkdTree map = MapOf(Yard(1, true, 40000));
  const auto scan = ScanOf(Yard(2, true, 3000), truth);
  NavState x = truth;
  x.position_m += Eigen::Vector3d(0.08, -0.05, 0.03);
  x.world_from_body = x.world_from_body * ExpSO3(Eigen::Vector3d(0.005, -0.004, 0.012));
  Covariance15 p = LoosePrior();
  config::OdometryOptions options;
  options.max_iterations = 10;
  const RegistrationResult r = RegisterScan(scan, map, options, &x, &p);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((x.position_m - truth.position_m).norm(), 0.003);
  EXPECT_LT(LogSO3(truth.world_from_body.transpose() * x.world_from_body).norm() * 180 / M_PI, 0.02);
  EXPECT_GT(r.num_inliers, scan.size() * 8 / 10);
  EXPECT_LT(r.rms_residual_m, 0.02);
  // The posterior is tighter than the prior where the scan constrains the pose.
  EXPECT_LT(p(kPos, kPos), LoosePrior()(kPos, kPos) * 0.1);
}

TEST(RegisterScan, OpenGroundIsDegenerate) {
  const NavState truth = TruePose();
  config::OdometryOptions options;
  const IkdTree yard_map = MapOf(Yard(1, true, 40000));
  const IkdTree ground_map = MapOf(Yard(1, false, 40000));
  NavState a = truth, b = truth;
  Covariance15 pa = LoosePrior(), pb = LoosePrior();
  const RegistrationResult yard = RegisterScan(ScanOf(Yard(2, true, 3000), truth), yard_map, options, &a, &pa);
  const RegistrationResult ground = RegisterScan(ScanOf(Yard(2, false, 3000), truth), ground_map, options, &b, &pb);
  // A plane constrains height, roll and pitch only: x, y and yaw get information
  // only from the noise in the fitted normals (5 mm noise over 10 cm spacing tilts
  // them by a few degrees), far less than walls give: 6.3 % of the yard's
  // with the default 4-neighbour planes (fewer points tilt the normals more
  // than 5 did, under 5 %).
  EXPECT_LT(ground.degeneracy, 0.1 * yard.degeneracy) << ground.degeneracy << " vs " << yard.degeneracy;
  EXPECT_GT(yard.degeneracy, 1e5);
  // ...and the least constrained direction is a horizontal translation.
  EXPECT_GT(ground.degenerate_direction.head<2>().norm(), 0.95);
  EXPECT_LT(yard.degenerate_direction.head<2>().norm(), 0.5);
}

TEST(RegisterScan, SameResultOnAnyThreadCount) {
  const NavState truth = TruePose();
  const IkdTree map = MapOf(Yard(1, true, 20000));
  const auto scan = ScanOf(Yard(3, true, 4000), truth);
  NavState a = truth, b = truth;
  a.position_m.x() += 0.05;
  b.position_m.x() += 0.05;
  Covariance15 pa = LoosePrior(), pb = LoosePrior();
  config::OdometryOptions options;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    RegisterScan(scan, map, options, &a, &pa);
  }
  RegisterScan(scan, map, options, &b, &pb);
  EXPECT_EQ(a.position_m, b.position_m);
  EXPECT_EQ(a.world_from_body, b.world_from_body);
}

}  // namespace
}  // namespace forestinv::odometry
