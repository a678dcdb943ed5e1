// The shipped range-image model on a survey it was not trained on: another
// preset (slope-20deg: 20° terrain, a rocking vehicle) and another seed.
//
// The bars are mIoU ≥ 0.85 and trunk IoU ≥ 0.85, and a higher trunk
// IoU than the geometric segmenter's. Scores are per point: single scans as
// labelled by the network; the labelled map: every scan's votes fused on the
// survey's points placed with the true poses (the truth map), which is what
// the segment stage gets when the odometry is exact; and those fused labels
// refined with the map's geometry as the stage does (trunk confirmed by the
// geometric segmenter, stems tracked into the crown, logs and rocks found as
// solid bumps over the ground). The refined labels meet the bars.

#include <gtest/gtest.h>

#include <filesystem>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/pipeline/evaluate_segmentation.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

TEST(RangeSegmenterSurveyTest, ShippedModelOnAHeldOutSurvey) {
  const std::string model = std::string(FORESTINV_SOURCE_DIR) + "/models/mid360.pt";
  ASSERT_TRUE(std::filesystem::exists(model)) << model << " is part of the repository";
  forestinv::testing::ScratchDir dir;
  Simulate(config::ResolveSections<config::SimConfig>(FindSimPreset("slope-20deg"),
                                                      {"run.seed=99", "platform.duration_s=12"}),
           dir / "sim", false);
  SegmentationEvalJob job;
  job.sources = {dir / "sim"};
  job.model_path = model;
  job.threads = 2;
  job.fuse_on_truth_map = true;
  const SegmentationEvalResult net = EvaluateNetworkOnScans(job);
  const eval::SegmentationMetrics geometric = EvaluateGeometricOnTruthMap(dir / "sim", config::SegmentOptions{});
  std::printf("network per scan (%zu scans, %.1f ms/scan):\n%s\nnetwork fused on the map:\n%s\n"
              "refined with the map's geometry:\n%s\ngeometric on the map:\n%s\n",
              net.scans, net.ms_per_scan_median, net.metrics.Format().c_str(), net.fused_metrics.Format().c_str(),
              net.refined_metrics.Format().c_str(), geometric.Format().c_str());
  ASSERT_GE(net.scans, 100u);
  ASSERT_TRUE(net.fused);
  constexpr int kGround = 1, kTrunk = 2, kFoliage = 3, kOther = 4;
  // Votes from many scans beat one scan's view.
  EXPECT_GT(net.fused_metrics.iou[kTrunk], net.metrics.iou[kTrunk]);
  EXPECT_GT(net.fused_metrics.overall_accuracy, net.metrics.overall_accuracy);
  // Floors of the shipped model (measured 2026-12-24: single scans ground
  // 0.923, trunk 0.729, accuracy 0.943; fused ground 0.938, trunk 0.783,
  // foliage 0.940, accuracy 0.956; refined trunk 0.919 (precision 0.997),
  // other 0.681, mIoU 0.880; geometric trunk 0.907, other 0.558, mIoU 0.847).
  EXPECT_GE(net.metrics.iou[kGround], 0.90);
  EXPECT_GE(net.metrics.iou[kTrunk], 0.69);
  EXPECT_GE(net.metrics.overall_accuracy, 0.93);
  EXPECT_GE(net.fused_metrics.iou[kGround], 0.91);
  EXPECT_GE(net.fused_metrics.iou[kTrunk], 0.74);
  EXPECT_GE(net.fused_metrics.iou[kFoliage], 0.91);
  EXPECT_GE(net.fused_metrics.overall_accuracy, 0.94);
  // The bars, on the labels the segment stage writes.
  EXPECT_GE(net.refined_metrics.iou[kTrunk], 0.85);
  EXPECT_GT(net.refined_metrics.iou[kTrunk], geometric.iou[kTrunk]);
  EXPECT_GE(net.refined_metrics.precision[kTrunk], 0.98);
  EXPECT_GE(net.refined_metrics.miou, 0.85);
  EXPECT_GE(net.refined_metrics.iou[kOther], 0.60);
  EXPECT_GT(net.refined_metrics.miou, geometric.miou);
  EXPECT_GE(net.refined_metrics.overall_accuracy, net.fused_metrics.overall_accuracy);
}

}  // namespace
}  // namespace forestinv::pipeline
