// `evaluate segmentation --work`: a run's labelled map scored against a
// simulated survey's truth map, on hand-made folders whose answer is known.
#include "forestinv/pipeline/evaluate_segmentation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <random>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/tum.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

namespace fs = std::filesystem;
constexpr int kGround = 1, kTrunk = 2, kFoliage = 3;

// Truth: a ground grid, a stem (trunk) and a crown (foliage). The run's
// frame is the truth's turned by 30° about z and shifted, as an odometry
// frame that starts at the first pose is; both trajectories say so.
struct Folders {
  forestinv::testing::ScratchDir dir;
  std::string sim, work;
  Eigen::Isometry3d run_from_truth = Eigen::Isometry3d::Identity();
  size_t stem_points = 0;
};

void MakeFolders(Folders* f, bool miss_half_the_stem) {
  f->sim = (f->dir.path() / "sim").string();
  f->work = (f->dir.path() / "work").string();
  fs::create_directories(f->sim);
  fs::create_directories(fs::path(f->work) / "segment");
  fs::create_directories(fs::path(f->work) / "odometry");
  f->run_from_truth = Eigen::Translation3d(5, -3, 0.2) * Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ());
  PointCloud truth;
  std::vector<double> label, tree;
  auto add = [&](const Eigen::Vector3d& p, int l) {
    truth.xyz.push_back(p);
    label.push_back(l);
    tree.push_back(l == kGround ? -1 : 1);
  };
  for (int x = 0; x < 40; ++x) {
    for (int y = 0; y < 40; ++y) add({0.1 * x, 0.1 * y, 0}, kGround);
  }
  for (int k = 0; k < 40; ++k) {
    for (int a = 0; a < 12; ++a) add({2 + 0.15 * std::cos(a * M_PI / 6), 2 + 0.15 * std::sin(a * M_PI / 6), 0.1 * k + 0.05}, kTrunk);
  }
  for (int k = 0; k < 300; ++k) add({1 + 0.01 * k, 3, 4.5 + 0.001 * k}, kFoliage);
  truth.AddField("label", FieldType::kUInt8) = label;
  truth.AddField("tree_id", FieldType::kInt32) = tree;
  io::WritePointCloud(f->sim + "/truth_map.pcd", truth);

  // The run's map: the same points in its frame, 5 mm off, labelled right
  // except (optionally) the upper half of the stem called foliage.
  PointCloud map;
  std::vector<double> run_label;
  for (size_t i = 0; i < truth.size(); ++i) {
    map.xyz.push_back(f->run_from_truth * (truth.xyz[i] + Eigen::Vector3d(0.005, 0, 0)));
    int l = static_cast<int>(label[i]);
    if (l == kTrunk) {
      ++f->stem_points;
      if (miss_half_the_stem && truth.xyz[i].z() > 2) l = kFoliage;
    }
    run_label.push_back(l);
  }
  map.xyz.push_back(f->run_from_truth * Eigen::Vector3d(50, 50, 50));  // nothing near it
  run_label.push_back(kFoliage);
  map.AddField("label", FieldType::kUInt8) = run_label;
  io::WritePointCloud(f->work + "/segment/map.pcd", map);

  std::vector<io::StampedPose> truth_poses, run_poses;
  for (int k = 0; k < 20; ++k) {
    Eigen::Isometry3d p = Eigen::Translation3d(0.2 * k, 0.05 * k * k * 0.1, 0.01 * k) *
                          Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ());
    truth_poses.push_back({1'000'000'000LL + k * 100'000'000LL, p});
    run_poses.push_back({1'000'000'000LL + k * 100'000'000LL, f->run_from_truth * p});
  }
  io::WriteTum(f->sim + "/trajectory.tum", truth_poses);
  io::WriteTum(f->work + "/odometry/trajectory.tum", run_poses);
}

TEST(EvaluateStageMapTest, AlignsTheRunToTheTruthAndScoresEachPointByItsNearestTruthPoint) {
  Folders f;
  MakeFolders(&f, /*miss_half_the_stem=*/true);
  const std::string out = (f.dir.path() / "scored.pcd").string();
  const StageMapEvalResult r = EvaluateStageMapOnTruth(f.sim, f.work, 0.05, out);
  EXPECT_TRUE(r.aligned);
  EXPECT_LT(r.ate_rmse_m, 1e-6);
  EXPECT_EQ(r.unmatched, 1u);  // the far point
  EXPECT_EQ(r.matched, r.map_points - 1);
  // Half the stem (z above 2 m: 20 of 40 rings) found, nothing else called trunk.
  EXPECT_NEAR(r.metrics.iou[kTrunk], 0.5, 1e-9);
  EXPECT_NEAR(r.metrics.precision[kTrunk], 1.0, 1e-9);
  EXPECT_NEAR(r.metrics.iou[kGround], 1.0, 1e-9);
  const double foliage = 300.0 / (300 + 0.5 * f.stem_points);
  EXPECT_NEAR(r.metrics.iou[kFoliage], foliage, 1e-9);
  // The scored map is in the truth's frame, with the truth beside the label.
  const PointCloud scored = io::ReadPointCloud(out);
  ASSERT_EQ(scored.size(), r.map_points);
  EXPECT_LT((scored.xyz[0] - Eigen::Vector3d(0.005, 0, 0)).norm(), 1e-4);
  ASSERT_NE(scored.FindField("truth"), nullptr);
  ASSERT_NE(scored.FindField("truth_tree_id"), nullptr);
  EXPECT_EQ(scored.FindField("truth")->values.back(), 0);  // unmatched
  EXPECT_EQ(scored.FindField("truth_tree_id")->values.back(), -1);
}

TEST(EvaluateStageMapTest, ATighterMatchDistanceLeavesFartherPointsUnscored) {
  Folders f;
  MakeFolders(&f, false);
  const StageMapEvalResult r = EvaluateStageMapOnTruth(f.sim, f.work, 0.004, "");
  EXPECT_EQ(r.matched, 0u);  // every point is 5 mm off
  EXPECT_EQ(r.unmatched, r.map_points);
}

TEST(EvaluateStageMapTest, MissingInputsAreNamed) {
  Folders f;
  MakeFolders(&f, false);
  fs::remove(fs::path(f.work) / "segment" / "map.pcd");
  try {
    EvaluateStageMapOnTruth(f.sim, f.work, 0.1, "");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("segment/map.pcd"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EvaluateStageMapOnTruth(f.sim, f.work, 0, ""), Error);
  Folders g;
  MakeFolders(&g, false);
  fs::remove(fs::path(g.sim) / "truth_map.pcd");
  EXPECT_THROW(EvaluateStageMapOnTruth(g.sim, g.work, 0.1, ""), Error);
}

}  // namespace
}  // namespace forestinv::pipeline
