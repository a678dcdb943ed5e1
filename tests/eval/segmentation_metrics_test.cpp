#include "forestinv/eval/segmentation_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {
namespace {

constexpr uint8_t U = 0, G = 1, T = 2, F = 3, O = 4;

// A hand-checked case. Truth / predicted pairs:
//   ground:  4 × G→G, 1 × G→F
//   trunk:   3 × T→T, 1 × T→F, 1 × T→U (unlabelled prediction: a miss)
//   foliage: 2 × F→F, 1 × F→T
//   (no other in truth; 1 × U→O is ignored, 1 × U→T is ignored)
// ground:  TP 4, FP 0, FN 1 → IoU 4/5; trunk: TP 3, FP 1, FN 2 → 3/6;
// foliage: TP 2, FP 2, FN 1 → 2/5; other: no union → left out.
TEST(SegmentationMetricsTest, HandCheckedConfusion) {
  const std::vector<uint8_t> truth = {G, G, G, G, G, T, T, T, T, T, F, F, F, U, U};
  const std::vector<uint8_t> pred = {G, G, G, G, F, T, T, T, F, U, F, F, T, O, T};
  const SegmentationMetrics m = EvaluateSegmentation(truth, pred);
  EXPECT_EQ(m.evaluated_points, 13);
  EXPECT_EQ(m.ignored_points, 2);
  EXPECT_EQ(m.confusion[T][U], 1);
  EXPECT_EQ(m.confusion[U][O], 1);
  EXPECT_DOUBLE_EQ(m.iou[G], 4.0 / 5);
  EXPECT_DOUBLE_EQ(m.iou[T], 3.0 / 6);
  EXPECT_DOUBLE_EQ(m.iou[F], 2.0 / 5);
  EXPECT_TRUE(std::isnan(m.iou[O]));
  EXPECT_EQ(m.miou_classes, 3);
  EXPECT_DOUBLE_EQ(m.miou, (4.0 / 5 + 3.0 / 6 + 2.0 / 5) / 3);
  EXPECT_DOUBLE_EQ(m.overall_accuracy, 9.0 / 13);
  EXPECT_DOUBLE_EQ(m.precision[T], 3.0 / 4);
  EXPECT_DOUBLE_EQ(m.recall[T], 3.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision[G], 1.0);
  EXPECT_DOUBLE_EQ(m.recall[F], 2.0 / 3);
}

// A class predicted but absent from the truth scores 0 and counts in the mean.
TEST(SegmentationMetricsTest, PredictedButAbsentClassScoresZero) {
  const SegmentationMetrics m = EvaluateSegmentation({G, G, F, F}, {G, G, F, O});
  EXPECT_DOUBLE_EQ(m.iou[O], 0.0);
  EXPECT_DOUBLE_EQ(m.iou[F], 0.5);
  EXPECT_EQ(m.miou_classes, 3);
  EXPECT_DOUBLE_EQ(m.miou, (1.0 + 0.5 + 0.0) / 3);
}

TEST(SegmentationMetricsTest, PerfectAndEmpty) {
  const SegmentationMetrics perfect = EvaluateSegmentation({G, T, F, O, U}, {G, T, F, O, F});
  EXPECT_DOUBLE_EQ(perfect.miou, 1.0);
  EXPECT_EQ(perfect.miou_classes, 4);
  EXPECT_DOUBLE_EQ(perfect.overall_accuracy, 1.0);

  const SegmentationMetrics empty = EvaluateSegmentation({U, U}, {G, T});
  EXPECT_EQ(empty.evaluated_points, 0);
  EXPECT_TRUE(std::isnan(empty.miou));
  EXPECT_TRUE(std::isnan(empty.overall_accuracy));
  EXPECT_EQ(empty.miou_classes, 0);
}

TEST(SegmentationMetricsTest, RejectsBadInput) {
  EXPECT_THROW(EvaluateSegmentation({G, G}, {G}), Error);
  EXPECT_THROW(EvaluateSegmentation({G, 5}, {G, G}), Error);
  EXPECT_THROW(EvaluateSegmentation({G}, {7}), Error);
}

TEST(SegmentationMetricsTest, FormatNamesEveryClass) {
  const std::string s = EvaluateSegmentation({G, T, F, O}, {G, T, F, F}).Format();
  for (const char* name : {"ground", "trunk", "foliage", "other", "mIoU", "accuracy"}) {
    EXPECT_NE(s.find(name), std::string::npos) << name << " in\n" << s;
  }
}

TEST(SegmentationMetricsTest, FormatShowsWhereEachClassWent) {
  // Two of four trunk points called foliage, the one "other" point called ground.
  const std::string s = EvaluateSegmentation({G, T, T, T, T, F, O}, {G, T, T, F, F, F, G}).Format();
  EXPECT_NE(s.find("trunk         0.000    0.500    0.500    0.000"), std::string::npos) << s;
  EXPECT_NE(s.find("other         1.000    0.000    0.000    0.000"), std::string::npos) << s;
}

}  // namespace
}  // namespace forestinv::eval
