// Semantic feedback (odometry.scan_labels) on a short simulated survey whose
// foliage sways in the wind (scene.wind_sway_m): with each scan's truth labels
// the foliage is left out of registration, and the trajectory is markedly
// better than registering everything; every scan is labelled, the output map
// keeps the foliage, the registration map does not take it in. A label log
// that does not fit the survey is a clear error naming it.
#include <gtest/gtest.h>

#include <cstdio>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/odometry/lidar_inertial_odometry.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "odometry/trajectory_alignment.hpp"
#include "support/test_support.hpp"

namespace forestinv::odometry {
namespace {

config::InputOptions SimInput() {
  config::InputOptions input;
  input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};  // the simulator's default
  return input;
}

Eigen::Isometry3d ImuFromLidar() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0, 0, 0.1);
  return t;
}

std::string Simulate(const ::forestinv::testing::ScratchDir& dir, const std::string& name,
                     const std::vector<std::string>& extra) {
  const std::string out = dir / name;
  std::vector<std::string> sets = {"run.seed=3", "run.threads=2", "platform.duration_s=20",
                                   "sensor.points_per_second=60000", "scene.wind_sway_m=0.3"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  pipeline::Simulate(config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset("paper-birch-25m"), sets),
                     out, false);
  return out;
}

// stride > 1: only every stride-th scan gets its labels (as the network with
// odometry.scan_labels_stride), the others take them from the labelled ones.
OdometryResult RunWithLabels(const std::string& survey, const std::string& label_log, int stride = 1) {
  const config::InputOptions input = SimInput();
  auto reader = io::OpenSurvey(survey + "/survey.bag", input);
  std::unique_ptr<io::SurveyReader> labels;
  ScanLabeller labeller;
  config::OdometryOptions options;
  options.scan_labels_stride = stride;
  if (!label_log.empty()) {
    labels = io::OpenSurvey(label_log, pipeline::ScanLabelLogInput(input));
    ScanLabeller from_log = LabelsFromLog(*labels);
    labeller = [from_log, stride, n = 0](Scan* scan) mutable {
      if (n++ % stride == 0) from_log(scan);
    };
  }
  return RunOdometry(*reader, options, ImuFromLidar(), {}, labeller);
}

class SemanticFeedbackTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ::forestinv::testing::ScratchDir();
    survey_ = Simulate(*dir_, "windy", {});
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static ::forestinv::testing::ScratchDir* dir_;
  static std::string survey_;
};
::forestinv::testing::ScratchDir* SemanticFeedbackTest::dir_ = nullptr;
std::string SemanticFeedbackTest::survey_;

TEST_F(SemanticFeedbackTest, LeavingSwayingFoliageOutOfRegistrationImprovesTheTrajectory) {
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  const OdometryResult all = RunWithLabels(survey_, "");
  const OdometryResult fed = RunWithLabels(survey_, survey_ + "/truth_labels.bag");
  const testing::Ate ate_all = testing::ComputeAte(all.trajectory, truth);
  const testing::Ate ate_fed = testing::ComputeAte(fed.trajectory, truth);
  std::printf("wind 0.3 m: ATE RMSE %.2f cm registering everything, %.2f cm without the foliage; "
              "registration map %zu -> %zu points\n",
              ate_all.rmse_m * 100, ate_fed.rmse_m * 100, all.diagnostics.back().map_points,
              fed.diagnostics.back().map_points);
  EXPECT_EQ(all.scans_labelled, 0u);
  EXPECT_EQ(all.foliage_points_not_registered, 0u);
  // Every scan had its labels (none unlabelled, no warning about it).
  EXPECT_EQ(fed.scans_unlabelled, 0u);
  EXPECT_GE(fed.scans_labelled, fed.trajectory.size());
  EXPECT_GT(fed.foliage_points_not_registered, 0u);
  // The bar: semantic feedback at least halves the error wind causes.
  EXPECT_LT(ate_fed.rmse_m, 0.5 * ate_all.rmse_m);
  EXPECT_LE(ate_fed.rmse_m, 0.01);
  // Foliage stays in the output map, not in the registration map.
  EXPECT_GT(static_cast<double>(fed.map.size()), 0.9 * static_cast<double>(all.map.size()));
  EXPECT_LT(fed.diagnostics.back().map_points, all.diagnostics.back().map_points);
}

// Labels for every third scan only: the scans between take their foliage from
// the voxels the labelled scans saw it in, and the trajectory is nearly as good.
TEST_F(SemanticFeedbackTest, ScansBetweenLabelledOnesTakeTheirFoliageFromThem) {
  const auto truth = io::ReadTum(survey_ + "/trajectory.tum");
  const OdometryResult all = RunWithLabels(survey_, "");
  const OdometryResult every = RunWithLabels(survey_, survey_ + "/truth_labels.bag");
  const OdometryResult third = RunWithLabels(survey_, survey_ + "/truth_labels.bag", 3);
  const double ate_all = testing::ComputeAte(all.trajectory, truth).rmse_m;
  const double ate_every = testing::ComputeAte(every.trajectory, truth).rmse_m;
  const double ate_third = testing::ComputeAte(third.trajectory, truth).rmse_m;
  std::printf("wind 0.3 m: ATE RMSE %.2f cm all registered, %.2f cm every scan labelled, %.2f cm every third\n",
              ate_all * 100, ate_every * 100, ate_third * 100);
  EXPECT_EQ(every.scans_labels_transferred, 0u);
  EXPECT_GT(third.scans_labels_transferred, third.trajectory.size() / 2);
  EXPECT_LT(third.scans_labelled, every.scans_labelled / 2);
  EXPECT_GT(third.foliage_points_not_registered, every.foliage_points_not_registered / 2);
  EXPECT_LT(ate_third, 0.5 * ate_all);
  EXPECT_LT(ate_third, 1.5 * ate_every + 0.001);
  EXPECT_TRUE(third.warnings.empty() || third.warnings[0].find("no labels") == std::string::npos);
}

TEST_F(SemanticFeedbackTest, ALabelLogThatDoesNotFitIsAnErrorNamingIt) {
  // The survey itself as the label log: its scans have no label field.
  try {
    RunWithLabels(survey_, survey_ + "/survey.bag");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("survey.bag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("label"), std::string::npos) << e.what();
  }
  // Another survey's labels: the same stamps, other point counts.
  const std::string other = Simulate(*dir_, "other", {"run.seed=4", "platform.duration_s=3"});
  try {
    RunWithLabels(survey_, other + "/truth_labels.bag");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other/truth_labels.bag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("points"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace forestinv::odometry
