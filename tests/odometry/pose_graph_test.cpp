// The pose graph on hand-made loops: odometry edges with a drift in heading
// and a loop edge with the truth pull the poses back onto the truth; a wrong
// loop edge under the Cauchy loss moves them far less than it would in plain
// least squares; without edges nothing moves.
#include "forestinv/odometry/pose_graph.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forestinv::odometry {
namespace {

Eigen::Isometry3d Pose(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, 0);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

// A 40-pose circle of radius 5 m: the truth.
std::vector<Eigen::Isometry3d> Circle() {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 40; ++i) {
    const double a = 2 * M_PI * i / 40.0;
    poses.push_back(Pose(5 * std::cos(a), 5 * std::sin(a), a + M_PI / 2));
  }
  return poses;
}

// Odometry that over-turns by `extra_rad` per step: the dead-reckoned poses and their edges.
void Odometry(const std::vector<Eigen::Isometry3d>& truth, double extra_rad, std::vector<Eigen::Isometry3d>* poses,
              std::vector<PoseGraphEdge>* edges) {
  poses->assign(1, truth[0]);
  edges->clear();
  for (size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Isometry3d step = truth[i - 1].inverse() * truth[i] * Pose(0, 0, extra_rad);
    poses->push_back(poses->back() * step);
    PoseGraphEdge e;
    e.from = i - 1;
    e.to = i;
    e.from_T_to = step;
    e.sigma_m = 0.01;
    e.sigma_rad = 0.002;
    edges->push_back(e);
  }
}

double MaxError(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i].translation() - b[i].translation()).norm());
  return worst;
}

TEST(PoseGraph, ALoopEdgeRemovesTheDrift) {
  const auto truth = Circle();
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;
  Odometry(truth, 0.002, &poses, &edges);
  const double before = MaxError(poses, truth);
  ASSERT_GT(before, 0.2);
  PoseGraphEdge loop;
  loop.from = 0;
  loop.to = truth.size() - 1;
  loop.from_T_to = truth.front().inverse() * truth.back();
  loop.sigma_m = 0.005;
  loop.sigma_rad = 0.001;
  loop.cauchy_scale = 9;
  edges.push_back(loop);
  const PoseGraphResult r = OptimisePoseGraph(poses, edges, 0.001);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.final_cost, r.initial_cost);
  const double after = MaxError(r.poses, truth);
  EXPECT_LT(after, 0.1 * before) << before << " -> " << after;
  EXPECT_TRUE(r.poses[0].isApprox(poses[0], 1e-12));  // the map frame stays
  EXPECT_LT((r.poses.back().translation() - truth.back().translation()).norm(), 0.01);
}

TEST(PoseGraph, AWrongLoopEdgeIsBoundedByTheRobustLoss) {
  const auto truth = Circle();
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;
  Odometry(truth, 0.0, &poses, &edges);  // perfect odometry
  PoseGraphEdge wrong;
  wrong.from = 0;
  wrong.to = 20;  // claims the far side of the circle is 2 m from the true place
  wrong.from_T_to = truth[0].inverse() * truth[20] * Pose(2.0, 0, 0);
  wrong.sigma_m = 0.01;
  wrong.sigma_rad = 0.002;
  auto plain = edges;
  plain.push_back(wrong);
  wrong.cauchy_scale = 9;
  auto robust = edges;
  robust.push_back(wrong);
  const double plain_error = MaxError(OptimisePoseGraph(poses, plain, 0).poses, truth);
  const double robust_error = MaxError(OptimisePoseGraph(poses, robust, 0).poses, truth);
  EXPECT_GT(plain_error, 0.5);
  EXPECT_LT(robust_error, 0.2 * plain_error) << robust_error << " vs " << plain_error;
}

TEST(PoseGraph, GravityFactorsKeepTheKeyframesLevel) {
  auto truth = Circle();
  std::vector<Eigen::Isometry3d> poses;
  std::vector<PoseGraphEdge> edges;
  Odometry(truth, 0.0, &poses, &edges);
  // A loop edge that asks for a tilt of the last pose.
  PoseGraphEdge loop;
  loop.from = 0;
  loop.to = truth.size() - 1;
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()).toRotationMatrix();
  loop.from_T_to = truth.front().inverse() * truth.back() * tilt;
  loop.sigma_m = 0.005;
  loop.sigma_rad = 0.001;
  edges.push_back(loop);
  auto tilt_of = [](const Eigen::Isometry3d& t) {
    return std::acos(std::min(1.0, (t.linear().transpose() * Eigen::Vector3d::UnitZ()).z()));
  };
  const double free_tilt = tilt_of(OptimisePoseGraph(poses, edges, 0).poses.back());
  const double held_tilt = tilt_of(OptimisePoseGraph(poses, edges, 1e-4).poses.back());
  EXPECT_GT(free_tilt, 0.005);
  EXPECT_LT(held_tilt, 0.2 * free_tilt);
}

TEST(PoseGraph, NoEdgesChangeNothing) {
  const auto truth = Circle();
  const PoseGraphResult r = OptimisePoseGraph(truth, {}, 0.001);
  ASSERT_EQ(r.poses.size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i) EXPECT_TRUE(r.poses[i].isApprox(truth[i]));
}

}  // namespace
}  // namespace forestinv::odometry
