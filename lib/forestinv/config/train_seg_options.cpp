#include "forestinv/config/train_seg_options.hpp"

#include <cmath>

namespace forestinv::config {

bool TrainSegOptions::Check(std::string* why) const {
  auto reject = [&](const char* what) {
    *why = what;
    return false;
  };
  if (sensor.empty()) return reject("sensor: must not be empty");
  if (rows < 1 || rows > 256) return reject("rows: must be in 1..256");
  if (cols < 8 || cols > 8192 || cols % 8 != 0) return reject("cols: must be a multiple of 8 in 8..8192");
  if (!(elevation_max_deg > elevation_min_deg) || elevation_min_deg < -90 || elevation_max_deg > 90) {
    return reject("elevation_min_deg, elevation_max_deg: must satisfy -90 <= min < max <= 90");
  }
  for (int w : widths) {
    if (w < 1 || w > 1024) return reject("widths: each must be in 1..1024");
  }
  if (scan_stride < 1) return reject("scan_stride: must be >= 1");
  if (max_scans < 0) return reject("max_scans: must be >= 0");
  if (!(val_fraction >= 0 && val_fraction < 1)) return reject("val_fraction: must be in [0, 1)");
  if (epochs < 1) return reject("epochs: must be >= 1");
  if (batch_size < 1) return reject("batch_size: must be >= 1");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate)) return reject("learning_rate: must be > 0");
  if (!(weight_decay >= 0) || !std::isfinite(weight_decay)) return reject("weight_decay: must be >= 0");
  if (warmup_steps < 0) return reject("warmup_steps: must be >= 0");
  if (!(aux_weight >= 0) || !std::isfinite(aux_weight)) return reject("aux_weight: must be >= 0");
  if (!(max_class_weight >= 1) || !std::isfinite(max_class_weight)) return reject("max_class_weight: must be >= 1");
  for (double f : class_weight_scale) {
    if (!(f > 0) || !std::isfinite(f)) return reject("class_weight_scale: each must be > 0");
  }
  if (crop_cols != 0 && (crop_cols < 8 || crop_cols % 8 != 0 || crop_cols > cols)) {
    return reject("crop_cols: must be 0 or a multiple of 8 up to cols");
  }
  if (!(tilt_deg >= 0 && tilt_deg <= 45)) return reject("tilt_deg: must be in [0, 45]");
  if (threads < 0) return reject("threads: must be >= 0");
  return true;
}

}  // namespace forestinv::config
