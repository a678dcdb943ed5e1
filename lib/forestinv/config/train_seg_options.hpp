#pragma once
// How `forestinv train-seg` trains the range-image network (section "train"
// of its --set keys): the projection and network size it bakes into the
// model, the optimiser and its schedule, augmentation and the data split.
// Defaults train the shipped MID360 model (models/README.md).
#include <array>
#include <cstdint>
#include <string>

#include "forestinv/config/input_options.hpp"

namespace forestinv::config {

struct TrainSegOptions {
  // --- What the model is for (stored in it) ---
  std::string sensor = "mid360";  // sensor name recorded in the model; the stage checks it
  int rows = 48;                  // range image rows
  int cols = 384;                 // range image columns (multiple of 8)
  double elevation_min_deg = -7.0;  // elevation band of the rows (deg)
  double elevation_max_deg = 52.0;
  bool rows_from_ring = false;    // ring scanners: a row per laser ring
  std::array<int, 4> widths{16, 32, 64, 64};  // encoder stage widths
  bool ela = true;                // ELA attention after each encoder stage

  // --- Data ---
  int scan_stride = 2;         // use every n-th scan of a log: neighbours are near copies
  int max_scans = 0;           // at most this many training scans in all (0 = no limit)
  double val_fraction = 0.1;   // the last part of each log, held out for validation

  // --- Optimiser ---
  int epochs = 24;
  int batch_size = 8;
  double learning_rate = 2e-3;  // AdamW peak rate, after a linear warm-up
  double weight_decay = 1e-4;
  int warmup_steps = 100;       // then cosine decay to 5 % of the peak
  double aux_weight = 0.4;      // weight of each auxiliary (multi-layer) loss
  // Classes weigh 1/sqrt(4 × their pixel share) in the loss, at most this: a
  // rare class counts, without the network calling everything unsure that class.
  double max_class_weight = 3.0;
  // Then multiplied by these (ground, trunk, foliage, other): > 1 trades a
  // class's precision for its recall.
  std::array<double, 4> class_weight_scale{1, 1, 1, 1};
  // Columns of the random azimuth window each training image is cut to
  // (0 = the whole image): cheaper steps, and a yaw augmentation.
  int crop_cols = 192;
  bool flip = true;             // mirror half the crops left-right (y → −y)
  // Each training scan is tilted by a random roll and pitch up to this (deg)
  // before projection: slopes and a rocking platform (0 = never).
  double tilt_deg = 20.0;

  uint64_t seed = 1;  // initial weights, shuffling, augmentation
  int threads = 0;    // 0 = all cores

  template <class V>
  void Visit(V& v) {
    v("sensor", sensor, "sensor name recorded in the model (mid360, vlp16, os1-64)");
    v("rows", rows, "range image rows");
    v("cols", cols, "range image columns (multiple of 8)");
    v("elevation_min_deg", elevation_min_deg, "lowest elevation of the rows (deg)");
    v("elevation_max_deg", elevation_max_deg, "highest elevation of the rows (deg)");
    v("rows_from_ring", rows_from_ring, "one row per laser ring (ring scanners)");
    v("widths", widths, "encoder stage widths (4 integers)");
    v("ela", ela, "ELA attention after each encoder stage");
    v("scan_stride", scan_stride, "use every n-th scan of a log");
    v("max_scans", max_scans, "at most this many training scans (0 = all)");
    v("val_fraction", val_fraction, "share of each log (its end) held out for validation");
    v("epochs", epochs, "passes over the training scans");
    v("batch_size", batch_size, "images per optimiser step");
    v("learning_rate", learning_rate, "AdamW peak learning rate");
    v("weight_decay", weight_decay, "AdamW weight decay");
    v("warmup_steps", warmup_steps, "steps of linear warm-up before the cosine decay");
    v("aux_weight", aux_weight, "weight of each auxiliary decoder loss");
    v("max_class_weight", max_class_weight, "largest loss weight of a rare class (>= 1)");
    v("class_weight_scale", class_weight_scale, "factors on the class weights (ground, trunk, foliage, other)");
    v("crop_cols", crop_cols, "columns of the random azimuth crop (0 = whole image)");
    v("flip", flip, "mirror half the crops left-right");
    v("tilt_deg", tilt_deg, "largest random roll and pitch of a training scan (deg; 0 = none)");
    v("seed", seed, "seed of weights, shuffling and augmentation");
    v("threads", threads, "worker threads; 0 = all cores");
  }
  bool Check(std::string* why) const;
};

// `train-seg`'s configuration: which topics of a log to read, and training.
struct TrainSegConfig {
  InputOptions input;
  TrainSegOptions train;
  template <class V>
  void VisitSections(V&& v) {
    v("input", input);
    v("train", train);
  }
};

}  // namespace forestinv::config
