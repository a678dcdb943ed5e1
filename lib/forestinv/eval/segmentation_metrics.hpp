#pragma once
// Semantic segmentation scores against labelled truth, with the SemanticKITTI
// definitions (Behley et al. 2019): a confusion matrix over the classes,
// IoU_c = TP_c / (TP_c + FP_c + FN_c), mIoU = the mean IoU over the classes
// 1..4 that occur in the truth or the predictions (a class predicted but never
// true scores 0; one neither true nor predicted is left out), overall accuracy = Σ TP / evaluated points. Points whose truth is
// unlabelled (class 0) are ignored entirely — neither a hit nor a false positive
// for what was predicted there — and a prediction of "unlabelled" on a labelled
// point counts as a miss of the true class.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/core/semantic_class.hpp"

namespace forestinv::eval {

struct SegmentationMetrics {
  // confusion[truth][predicted], counts of points, classes by SemanticClass value.
  std::array<std::array<int64_t, kNumSemanticClasses>, kNumSemanticClasses> confusion{};
  std::array<double, kNumSemanticClasses> iou{};        // NaN for a class never in truth nor predicted
  std::array<double, kNumSemanticClasses> precision{};  // TP / (TP + FP), NaN when never predicted
  std::array<double, kNumSemanticClasses> recall{};     // TP / (TP + FN), NaN when absent from truth
  double miou = 0;              // mean IoU over the classes 1..4 with a union (NaN when none)
  int miou_classes = 0;         // how many classes that mean is over
  double overall_accuracy = 0;  // NaN when no point is evaluated
  int64_t evaluated_points = 0; // points with a labelled truth
  int64_t ignored_points = 0;   // points whose truth is unlabelled

  // Adds one point; values outside 0..4 are an Error.
  void Add(uint8_t truth, uint8_t predicted);
  // Computes iou, precision, recall, miou and overall_accuracy from the confusion matrix.
  void Finish();
  // A short table: per-class IoU, precision and recall, mIoU, accuracy.
  std::string Format() const;
};

// Scores `predicted` against `truth` (same length, else Error). Truth labels
// and predictions are SemanticClass values.
SegmentationMetrics EvaluateSegmentation(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& predicted);

}  // namespace forestinv::eval
