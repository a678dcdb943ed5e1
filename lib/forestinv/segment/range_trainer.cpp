#include "forestinv/segment/range_trainer.hpp"

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/segment/network_backend.hpp"
#include "forestinv/segment/range_segmenter.hpp"

namespace forestinv::segment {
namespace {

constexpr int kClasses = 4;
constexpr int8_t kIgnore = -1;

}  // namespace

TrainingImage MakeTrainingImage(const RangeImage& image, const std::vector<uint8_t>& point_labels) {
  if (point_labels.size() != image.pixel.size()) throw Error("training image: labels do not match the points");
  TrainingImage t;
  t.channels = image.channels;
  t.target.assign(image.Pixels(), static_cast<int8_t>(kIgnore));
  for (size_t px = 0; px < image.Pixels(); ++px) {
    const int32_t w = image.winner[px];
    if (w < 0) continue;
    const uint8_t label = point_labels[static_cast<size_t>(w)];
    if (label >= 1 && label <= kClasses) t.target[px] = static_cast<int8_t>(label - 1);
  }
  return t;
}

TrainingImage ProjectTrainingScan(const TrainingScan& scan, const RangeImageSpec& spec) {
  return MakeTrainingImage(ProjectPoints(scan.xyz, scan.intensity, scan.ring, spec), scan.label);
}

void ComputeInputStatistics(const std::vector<TrainingImage>& images, std::array<float, kRangeChannels>* mean,
                            std::array<float, kRangeChannels>* stddev) {
  std::array<double, kRangeChannels> sum{}, sum2{};
  double filled = 0;
  for (const auto& im : images) {
    const size_t pixels = im.target.size();
    const float* mask = im.channels.data() + kChannelMask * pixels;
    for (size_t px = 0; px < pixels; ++px) {
      if (mask[px] <= 0) continue;
      filled += 1;
      for (int c = 0; c < kChannelMask; ++c) {
        const double v = im.channels[c * pixels + px];
        sum[c] += v;
        sum2[c] += v * v;
      }
    }
  }
  if (filled == 0) throw Error("training data: no range image holds a point");
  for (int c = 0; c < kRangeChannels; ++c) {
    if (c == kChannelMask) {
      (*mean)[c] = 0;
      (*stddev)[c] = 1;
      continue;
    }
    const double m = sum[c] / filled;
    const double var = std::max(0.0, sum2[c] / filled - m * m);
    (*mean)[c] = static_cast<float>(m);
    (*stddev)[c] = static_cast<float>(std::max(std::sqrt(var), 1e-3));
  }
}

nlohmann::json EpochReport::ToJson() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"epoch", epoch},
          {"train_loss", num(train_loss)},
          {"steps", steps},
          {"seconds", seconds},
          {"val_miou", num(val_miou)},
          {"val_iou", {{"ground", num(val_iou[0])}, {"trunk", num(val_iou[1])}, {"foliage", num(val_iou[2])},
                       {"other", num(val_iou[3])}}},
          {"val_accuracy", num(val_accuracy)}};
}

struct RangeNetTrainer::Impl {
  std::unique_ptr<NetworkTrainer> backend;
};

RangeNetTrainer::RangeNetTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                                 std::vector<TrainingScan> train, const std::vector<TrainingScan>& val)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw Error("train." + why);
  if (train.empty()) throw Error("training data: no training images");
  for (const auto& scan : train) {
    if (scan.label.size() != scan.xyz.size()) throw Error("training data: a scan's labels do not match its points");
  }
  TuneAllocatorForNetworks();
  impl_->backend = TorchBackend().NewTrainer(options, meta, std::move(train), val);
}

RangeNetTrainer::~RangeNetTrainer() = default;

int RangeNetTrainer::epochs_done() const { return impl_->backend->epochs_done(); }
double RangeNetTrainer::best_val_miou() const { return impl_->backend->best_val_miou(); }
const std::array<float, 4>& RangeNetTrainer::class_weights() const { return impl_->backend->class_weights(); }

EpochReport RangeNetTrainer::RunEpoch(const std::function<void(int64_t, int64_t)>& on_step) {
  return impl_->backend->RunEpoch(on_step);
}

void RangeNetTrainer::SaveModel(const std::string& path, const nlohmann::json& training) const {
  impl_->backend->SaveModel(path, training);
}

void RangeNetTrainer::SaveCheckpoint(const std::string& path) const { impl_->backend->SaveCheckpoint(path); }

void RangeNetTrainer::LoadCheckpoint(const std::string& path) { impl_->backend->LoadCheckpoint(path); }

}  // namespace forestinv::segment
