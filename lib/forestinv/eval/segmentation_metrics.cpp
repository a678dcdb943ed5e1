#include "forestinv/eval/segmentation_metrics.hpp"

#include <fmt/format.h>

#include <cmath>

#include "forestinv/core/error.hpp"

namespace forestinv::eval {

namespace {

constexpr int kUnlabelled = static_cast<int>(SemanticClass::kUnlabelled);

double Ratio(int64_t num, int64_t den) { return den > 0 ? static_cast<double>(num) / den : NAN; }

}  // namespace

void SegmentationMetrics::Add(uint8_t truth, uint8_t predicted) {
  if (truth >= kNumSemanticClasses || predicted >= kNumSemanticClasses) {
    throw Error(fmt::format("segmentation metrics: class out of range (truth {}, predicted {})", truth, predicted));
  }
  ++confusion[truth][predicted];
}

void SegmentationMetrics::Finish() {
  evaluated_points = 0;
  ignored_points = 0;
  int64_t correct = 0;
  for (int t = 0; t < kNumSemanticClasses; ++t) {
    for (int p = 0; p < kNumSemanticClasses; ++p) {
      if (t == kUnlabelled) {
        ignored_points += confusion[t][p];
        continue;
      }
      evaluated_points += confusion[t][p];
      if (t == p) correct += confusion[t][p];
    }
  }
  overall_accuracy = Ratio(correct, evaluated_points);
  double sum = 0;
  miou_classes = 0;
  iou[kUnlabelled] = precision[kUnlabelled] = recall[kUnlabelled] = NAN;
  for (int c = 1; c < kNumSemanticClasses; ++c) {
    const int64_t tp = confusion[c][c];
    int64_t fp = 0, fn = 0;
    for (int o = 0; o < kNumSemanticClasses; ++o) {
      if (o == c) continue;
      fn += confusion[c][o];                      // a true c called something else (or unlabelled)
      if (o != kUnlabelled) fp += confusion[o][c];  // called c where the truth is another class
    }
    iou[c] = Ratio(tp, tp + fp + fn);
    precision[c] = Ratio(tp, tp + fp);
    recall[c] = Ratio(tp, tp + fn);
    if (std::isfinite(iou[c])) {
      sum += iou[c];
      ++miou_classes;
    }
  }
  miou = miou_classes > 0 ? sum / miou_classes : NAN;
}

std::string SegmentationMetrics::Format() const {
  std::string out = fmt::format("{:<10} {:>7} {:>9} {:>7} {:>12}\n", "class", "IoU", "precision", "recall", "points");
  for (int c = 1; c < kNumSemanticClasses; ++c) {
    int64_t points = 0;
    for (int p = 0; p < kNumSemanticClasses; ++p) points += confusion[c][p];
    out += fmt::format("{:<10} {:>7.3f} {:>9.3f} {:>7.3f} {:>12}\n", SemanticClassName(static_cast<SemanticClass>(c)),
                       iou[c], precision[c], recall[c], points);
  }
  out += fmt::format("mIoU {:.3f} over {} classes, overall accuracy {:.3f}, {} points ({} unlabelled ignored)\n", miou,
                     miou_classes, overall_accuracy, evaluated_points, ignored_points);
  // Where each class's points went: the row of a true class, as shares of its points.
  out += fmt::format("{:<10}", "truth \\ as");
  for (int p = 1; p < kNumSemanticClasses; ++p) out += fmt::format(" {:>8}", SemanticClassName(static_cast<SemanticClass>(p)));
  out += "\n";
  for (int c = 1; c < kNumSemanticClasses; ++c) {
    int64_t points = 0;
    for (int p = 0; p < kNumSemanticClasses; ++p) points += confusion[c][p];
    out += fmt::format("{:<10}", SemanticClassName(static_cast<SemanticClass>(c)));
    for (int p = 1; p < kNumSemanticClasses; ++p) out += fmt::format(" {:>8.3f}", Ratio(confusion[c][p], points));
    out += "\n";
  }
  return out;
}

SegmentationMetrics EvaluateSegmentation(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& predicted) {
  if (truth.size() != predicted.size()) {
    throw Error(fmt::format("segmentation metrics: {} truth labels but {} predictions", truth.size(), predicted.size()));
  }
  SegmentationMetrics m;
  for (size_t i = 0; i < truth.size(); ++i) m.Add(truth[i], predicted[i]);
  m.Finish();
  return m;
}

}  // namespace forestinv::eval
