#pragma once
// Training of the range-image network (segment_torch/range_net.hpp) on labelled range
// images: AdamW with a linear warm-up and cosine decay, class-weighted cross
// entropy with the empty and unlabelled pixels ignored, auxiliary losses on
// the coarser decoder outputs (multi-layer supervision, SqueezeSegV3), random
// azimuth crops (a yaw augmentation that also makes steps cheaper) and
// left-right mirroring; pixel IoU on the validation images after each epoch.
// Seeded: the same data and options give the same model on the same thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/config/train_seg_options.hpp"
#include "forestinv/segment/range_image.hpp"
#include "forestinv/segment/range_model.hpp"

namespace forestinv::segment {

// A labelled scan as training keeps it: projected again at every step, after
// a random tilt (roll and pitch up to TrainSegOptions::tilt_deg), so the
// network sees sloped ground and a rocking platform, not only the training
// surveys' own attitudes.
struct TrainingScan {
  std::vector<Eigen::Vector3f> xyz;  // LiDAR frame
  std::vector<float> intensity;      // empty or one per point
  std::vector<int> ring;             // empty or one per point
  std::vector<uint8_t> label;        // SemanticClass per point
};

struct TrainingImage {
  std::vector<float> channels;  // raw channels, as RangeImage::channels
  std::vector<int8_t> target;   // per pixel: class index 0..3 (SemanticClass − 1), −1 ignored
};

// The pixel targets of a projected scan from its points' SemanticClass labels
// (the label of the point each pixel shows; unlabelled points are ignored).
TrainingImage MakeTrainingImage(const RangeImage& image, const std::vector<uint8_t>& point_labels);

// The untilted training image of a scan.
TrainingImage ProjectTrainingScan(const TrainingScan& scan, const RangeImageSpec& spec);

// Mean and standard deviation of each channel over the filled pixels (the
// mask channel stays 0 / 1). Throws Error when no pixel is filled.
void ComputeInputStatistics(const std::vector<TrainingImage>& images, std::array<float, kRangeChannels>* mean,
                            std::array<float, kRangeChannels>* stddev);

struct EpochReport {
  int epoch = 0;  // 1-based
  double train_loss = 0;
  int64_t steps = 0;
  double seconds = 0;
  // Validation, pixel-wise over the labelled pixels (NaN without validation images).
  double val_miou = 0;
  std::array<double, 4> val_iou{};  // ground, trunk, foliage, other
  double val_accuracy = 0;
  nlohmann::json ToJson() const;
};

class RangeNetTrainer {
 public:
  // meta: the projection, network shape and input statistics to train with.
  // Validation scans are projected once, untilted.
  RangeNetTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                  std::vector<TrainingScan> train, const std::vector<TrainingScan>& val);
  ~RangeNetTrainer();

  int epochs_done() const;
  double best_val_miou() const;
  const std::array<float, 4>& class_weights() const;
  // One pass over the training images, then validation. on_step(step, steps) after each step.
  EpochReport RunEpoch(const std::function<void(int64_t, int64_t)>& on_step = {});
  // The model as it is now, with `training` recorded in its description.
  void SaveModel(const std::string& path, const nlohmann::json& training) const;
  // Weights, optimiser state, epoch and random state, so a later run resumes
  // exactly; LoadCheckpoint throws Error naming the path when it does not fit.
  void SaveCheckpoint(const std::string& path) const;
  void LoadCheckpoint(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace forestinv::segment
