#include "forestinv/pipeline/train_seg.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/log_messages.hpp"
#include "forestinv/core/progress.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/segment/range_image.hpp"

namespace forestinv::pipeline {
namespace fs = std::filesystem;
namespace {

segment::RangeModelMeta MetaFor(const config::TrainSegOptions& o) {
  segment::RangeModelMeta meta;
  meta.sensor = o.sensor;
  meta.spec.rows = o.rows;
  meta.spec.cols = o.cols;
  meta.spec.elevation_min_deg = o.elevation_min_deg;
  meta.spec.elevation_max_deg = o.elevation_max_deg;
  meta.spec.rows_from_ring = o.rows_from_ring;
  meta.shape.widths = o.widths;
  meta.shape.ela = o.ela;
  return meta;
}

struct Scans {
  std::vector<segment::TrainingScan> train, val;
  nlohmann::json sources = nlohmann::json::array();
};

segment::TrainingScan ToTrainingScan(const LabelledScan& s) {
  segment::TrainingScan t;
  t.xyz.reserve(s.scan.size());
  for (const auto& p : s.scan.xyz) t.xyz.push_back(p.cast<float>());
  if (const PointField* f = s.scan.FindField(fields::kIntensity)) t.intensity.assign(f->values.begin(), f->values.end());
  if (const PointField* f = s.scan.FindField(fields::kRing)) {
    for (double v : f->values) t.ring.push_back(static_cast<int>(v));
  }
  t.label = s.label;
  return t;
}

Scans LoadScans(const TrainSegJob& job) {
  Scans out;
  const auto kitti = ParseKittiClassMap(job.kitti_class_map);
  const int stride = job.options.scan_stride;
  for (const std::string& source : job.sources) {
    const size_t total = CountLabelledScans(source, job.input);
    const size_t used = (total + static_cast<size_t>(stride) - 1) / static_cast<size_t>(stride);
    // The end of each log is held out, at least one scan when asked for any.
    size_t val_count = static_cast<size_t>(std::floor(job.options.val_fraction * double(used)));
    if (job.options.val_fraction > 0 && val_count == 0 && used > 1) val_count = 1;
    const size_t first_val = used - val_count;
    Progress progress("train-seg: reading " + fs::path(source).filename().string(), used, "scans");
    size_t k = 0, points = 0;
    ReadLabelledScans(source, job.input, stride, kitti, [&](const LabelledScan& s) {
      auto& set = k < first_val ? out.train : out.val;
      set.push_back(ToTrainingScan(s));
      points += s.scan.size();
      ++k;
      progress.Advance();
    });
    progress.Finish();
    out.sources.push_back({{"path", fs::path(source).lexically_normal().string()},
                           {"kind", LabelledSourceKind(source)},
                           {"scans", k},
                           {"validation_scans", val_count},
                           {"points", points}});
    if (job.options.max_scans > 0 && out.train.size() > static_cast<size_t>(job.options.max_scans)) {
      out.train.resize(static_cast<size_t>(job.options.max_scans));
    }
  }
  return out;
}

}  // namespace

std::string CheckpointPath(const std::string& model_path) { return model_path + ".ckpt"; }

TrainSegOutcome TrainSegmentation(const TrainSegJob& job) {
  std::string why;
  if (!job.options.Check(&why)) throw Error("train." + why);
  if (job.sources.empty()) throw Error("train-seg: no training data given");
  if (job.model_path.empty()) throw Error("train-seg: no model path given");
  const fs::path out_dir = fs::path(job.model_path).parent_path();
  if (!out_dir.empty() && !fs::is_directory(out_dir)) {
    throw Error(job.model_path + ": folder " + out_dir.string() + " does not exist");
  }
  const std::string checkpoint = CheckpointPath(job.model_path);
  if (job.resume && !fs::exists(checkpoint)) throw Error(checkpoint + ": no checkpoint to resume from");

  const auto start = std::chrono::steady_clock::now();
  segment::RangeModelMeta meta = MetaFor(job.options);
  Scans images = LoadScans(job);
  if (images.train.empty()) throw Error("train-seg: the sources hold no training scans");
  {
    std::vector<segment::TrainingImage> untilted;
    untilted.reserve(images.train.size());
    for (const auto& scan : images.train) untilted.push_back(segment::ProjectTrainingScan(scan, meta.spec));
    segment::ComputeInputStatistics(untilted, &meta.mean, &meta.stddev);
  }
  TrainSegOutcome outcome;
  outcome.train_images = images.train.size();
  outcome.val_images = images.val.size();
  spdlog::info("train-seg: {} training and {} validation images ({}), {} epochs", outcome.train_images,
               outcome.val_images, meta.spec.Describe(), job.options.epochs);

  segment::RangeNetTrainer trainer(job.options, meta, std::move(images.train), images.val);
  images.val.clear();
  if (job.resume) {
    trainer.LoadCheckpoint(checkpoint);
    spdlog::info("train-seg: resumed from {} after epoch {}", checkpoint, trainer.epochs_done());
  }
  {
    const auto& w = trainer.class_weights();
    spdlog::info("train-seg: class weights ground {:.2f}, trunk {:.2f}, foliage {:.2f}, other {:.2f}", w[0], w[1], w[2],
                 w[3]);
  }
  nlohmann::json history = nlohmann::json::array();
  nlohmann::json training = {{"command", job.command},
                             {"sources", images.sources},
                             {"options", config::ToJson(job.options)},
                             {"class_weights", trainer.class_weights()},
                             {"train_images", outcome.train_images},
                             {"validation_images", outcome.val_images}};
  double best = trainer.best_val_miou();
  while (trainer.epochs_done() < job.options.epochs) {
    const int epoch = trainer.epochs_done() + 1;
    Progress progress(fmt::format("train-seg: epoch {}/{}", epoch, job.options.epochs), 0, "steps");
    const segment::EpochReport r = trainer.RunEpoch([&](int64_t, int64_t) { progress.Advance(); });
    progress.Finish();
    outcome.epochs.push_back(r);
    history.push_back(r.ToJson());
    spdlog::info("train-seg: epoch {}: loss {:.4f}, validation mIoU {:.3f} (ground {:.3f}, trunk {:.3f}, foliage "
                 "{:.3f}, other {:.3f}), {:.0f} s",
                 r.epoch, r.train_loss, r.val_miou, r.val_iou[0], r.val_iou[1], r.val_iou[2], r.val_iou[3],
                 r.seconds);
    // The model file holds the best epoch; without validation, the latest.
    const bool improved = !std::isfinite(r.val_miou) || r.val_miou > best || !fs::exists(job.model_path);
    if (improved) {
      if (std::isfinite(r.val_miou)) best = r.val_miou;
      training["best_epoch"] = r.epoch;
      training["validation"] = r.ToJson();
      outcome.best_epoch = r.epoch;
    }
    training["epochs"] = history;
    training["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (improved) trainer.SaveModel(job.model_path, training);
    trainer.SaveCheckpoint(checkpoint);
  }
  outcome.best_val_miou = best;
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  fs::remove(checkpoint);
  return outcome;
}

}  // namespace forestinv::pipeline
