#pragma once
// `forestinv train-seg`: trains the range-image network on labelled scans
// (labelled_scans.hpp) and writes a model file the segment stage loads. The
// last val_fraction of each source is held out (neighbouring scans are near
// copies, so a random split would validate on the training data). The model
// file always holds the best epoch by validation mIoU; a checkpoint beside it
// (<model>.ckpt) after every epoch lets `--resume` continue an interrupted run
// exactly; it is removed when training completes.
#include <string>
#include <vector>

#include "forestinv/config/input_options.hpp"
#include "forestinv/config/train_seg_options.hpp"
#include "forestinv/segment/range_trainer.hpp"

namespace forestinv::pipeline {

struct TrainSegJob {
  std::vector<std::string> sources;  // simulated survey folders or SemanticKITTI sequences
  std::string model_path;            // the model file to write
  bool resume = false;               // continue from <model_path>.ckpt
  config::TrainSegOptions options;
  config::InputOptions input;        // topics and range cut for logs
  std::string kitti_class_map;       // overrides, "id:class,..."
  std::string command;               // recorded in the model for reproduction
};

struct TrainSegOutcome {
  size_t train_images = 0, val_images = 0;
  std::vector<segment::EpochReport> epochs;  // including resumed-over ones' absence: only this run's
  int best_epoch = 0;
  double best_val_miou = 0;
  double seconds = 0;
};

TrainSegOutcome TrainSegmentation(const TrainSegJob& job);

// The checkpoint file of a model path.
std::string CheckpointPath(const std::string& model_path);

}  // namespace forestinv::pipeline
