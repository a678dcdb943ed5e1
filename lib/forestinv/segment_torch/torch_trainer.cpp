// The training loop of the plugin (RangeNetTrainer checks its inputs first).
#include <torch/torch.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "forestinv/core/error.hpp"
#include "forestinv/segment_torch/range_model_file.hpp"
#include "forestinv/segment_torch/torch_backend.hpp"

namespace forestinv::segment {
namespace {

constexpr int kClasses = 4;
constexpr int64_t kIgnore = -1;

// Pixel confusion → IoU per class, mIoU over the classes with a union, accuracy.
void ScoreConfusion(const std::array<std::array<int64_t, kClasses>, kClasses>& confusion, EpochReport* r) {
  int64_t hits = 0, total = 0;
  double sum = 0;
  int classes = 0;
  for (int c = 0; c < kClasses; ++c) {
    int64_t tp = confusion[c][c], fp = 0, fn = 0;
    for (int o = 0; o < kClasses; ++o) {
      total += confusion[c][o];
      if (o == c) continue;
      fn += confusion[c][o];
      fp += confusion[o][c];
    }
    hits += tp;
    const int64_t u = tp + fp + fn;
    r->val_iou[c] = u > 0 ? double(tp) / double(u) : std::numeric_limits<double>::quiet_NaN();
    if (u > 0) {
      sum += r->val_iou[c];
      ++classes;
    }
  }
  r->val_miou = classes > 0 ? sum / classes : std::numeric_limits<double>::quiet_NaN();
  r->val_accuracy = total > 0 ? double(hits) / double(total) : std::numeric_limits<double>::quiet_NaN();
}


struct TrainerState {
  config::TrainSegOptions options;
  RangeModelMeta meta;
  std::vector<TrainingScan> train;
  std::vector<TrainingImage> val;
  RangeNet net{nullptr};
  std::unique_ptr<torch::optim::AdamW> optimizer;
  std::mt19937_64 rng;
  int epoch = 0;
  int64_t step = 0;
  double best_miou = -1;
  std::array<float, 4> class_weights{1, 1, 1, 1};

  int64_t TotalSteps() const {
    const int64_t per_epoch = (static_cast<int64_t>(train.size()) + options.batch_size - 1) / options.batch_size;
    return per_epoch * options.epochs;
  }

  double LearningRate() const {
    const double peak = options.learning_rate;
    if (step < options.warmup_steps) return peak * double(step + 1) / double(options.warmup_steps + 1);
    const double span = std::max<int64_t>(1, TotalSteps() - options.warmup_steps);
    const double t = std::min(1.0, double(step - options.warmup_steps) / span);
    return peak * (0.05 + 0.95 * 0.5 * (1.0 + std::cos(M_PI * t)));
  }

  // One augmented, normalised crop of image `index` into batch slot `slot`.
  void FillSlot(const TrainingImage& im, int64_t crop_start, bool mirror, int crop_cols, float* input,
                int64_t* target) const {
    const int rows = meta.spec.rows, cols = meta.spec.cols;
    const size_t pixels = static_cast<size_t>(rows) * static_cast<size_t>(cols);
    const float* mask = im.channels.data() + kChannelMask * pixels;
    for (int c = 0; c < kRangeChannels; ++c) {
      const float* in = im.channels.data() + c * pixels;
      const float mean = c == kChannelMask ? 0.0f : meta.mean[c];
      const float inv = c == kChannelMask ? 1.0f : 1.0f / meta.stddev[c];
      // Mirroring the azimuth is the reflection y → −y.
      const float sign = (mirror && c == kChannelY) ? -1.0f : 1.0f;
      for (int r = 0; r < rows; ++r) {
        for (int j = 0; j < crop_cols; ++j) {
          const int src_j = mirror ? crop_cols - 1 - j : j;
          const size_t src = static_cast<size_t>(r) * cols + static_cast<size_t>((crop_start + src_j) % cols);
          const float v = c == kChannelMask ? in[src] : (sign * in[src] - mean) * inv * mask[src];
          input[(static_cast<size_t>(c) * rows + r) * crop_cols + j] = v;
          if (c == 0) target[static_cast<size_t>(r) * crop_cols + j] = im.target[src];
        }
      }
    }
  }

  void ComputeClassWeights() {
    std::array<double, kClasses> count{};
    for (const auto& scan : train) {
      const TrainingImage im = ProjectTrainingScan(scan, meta.spec);
      for (int8_t t : im.target) {
        if (t >= 0) count[t] += 1;
      }
    }
    const double total = std::accumulate(count.begin(), count.end(), 0.0);
    if (total == 0) throw Error("training data: no labelled pixel");
    // Inverse square root of the class frequency, so rare trunks count without
    // the loss becoming all trunk; capped for classes that hardly occur.
    for (int c = 0; c < kClasses; ++c) {
      const double f = std::max(count[c] / total, 1e-4);
      class_weights[c] = static_cast<float>(std::min(options.max_class_weight, 1.0 / std::sqrt(f * kClasses)) *
                                            options.class_weight_scale[c]);
    }
  }

  // A training scan tilted by a random roll and pitch, projected.
  TrainingImage Augmented(const TrainingScan& scan) {
    if (options.tilt_deg <= 0) return ProjectTrainingScan(scan, meta.spec);
    std::uniform_real_distribution<double> tilt(-options.tilt_deg * M_PI / 180, options.tilt_deg * M_PI / 180);
    const double roll = tilt(rng), pitch = tilt(rng);
    const Eigen::Matrix3f r = (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix()
                                  .cast<float>();
    std::vector<Eigen::Vector3f> xyz(scan.xyz.size());
    for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = r * scan.xyz[i];
    return MakeTrainingImage(ProjectPoints(xyz, scan.intensity, scan.ring, meta.spec), scan.label);
  }

  EpochReport Validate() {
    EpochReport r;
    std::array<std::array<int64_t, kClasses>, kClasses> confusion{};
    if (val.empty()) {
      r.val_miou = r.val_accuracy = std::numeric_limits<double>::quiet_NaN();
      r.val_iou.fill(std::numeric_limits<double>::quiet_NaN());
      return r;
    }
    net->eval();
    {
      torch::InferenceMode guard;
      const int rows = meta.spec.rows, cols = meta.spec.cols;
      for (size_t i = 0; i < val.size(); i += 8) {
        const int64_t b = static_cast<int64_t>(std::min<size_t>(8, val.size() - i));
        torch::Tensor input = torch::empty({b, kRangeChannels, rows, cols});
        torch::Tensor target = torch::empty({b, rows, cols}, torch::kInt64);
        for (int64_t s = 0; s < b; ++s) {
          FillSlot(val[i + s], 0, false, cols, input[s].data_ptr<float>(), target[s].data_ptr<int64_t>());
        }
        const torch::Tensor predicted = net->forward(input)[0].argmax(1).contiguous();
        const int64_t* p = predicted.data_ptr<int64_t>();
        const int64_t* t = target.data_ptr<int64_t>();
        for (int64_t k = 0; k < predicted.numel(); ++k) {
          if (t[k] >= 0) confusion[t[k]][p[k]] += 1;
        }
      }
    }
    net->train();
    ScoreConfusion(confusion, &r);
    return r;
  }
};

class TorchTrainer final : public NetworkTrainer {
 public:
  TorchTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta, std::vector<TrainingScan> train,
               const std::vector<TrainingScan>& val);
  int epochs_done() const override { return state_.epoch; }
  double best_val_miou() const override { return state_.best_miou; }
  const std::array<float, 4>& class_weights() const override { return state_.class_weights; }
  EpochReport RunEpoch(const std::function<void(int64_t, int64_t)>& on_step) override;
  void SaveModel(const std::string& path, const nlohmann::json& training) const override;
  void SaveCheckpoint(const std::string& path) const override;
  void LoadCheckpoint(const std::string& path) override;

 private:
  TrainerState state_;
};

TorchTrainer::TorchTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                           std::vector<TrainingScan> train, const std::vector<TrainingScan>& val) {
  TrainerState& m = state_;
  m.options = options;
  m.meta = meta;
  m.train = std::move(train);
  for (const auto& scan : val) m.val.push_back(ProjectTrainingScan(scan, meta.spec));
  if (options.threads > 0) torch::set_num_threads(options.threads);
  torch::manual_seed(options.seed);
  m.rng.seed(options.seed);
  m.net = RangeNet(meta.shape);
  m.net->train();
  m.optimizer = std::make_unique<torch::optim::AdamW>(
      m.net->parameters(), torch::optim::AdamWOptions(options.learning_rate).weight_decay(options.weight_decay));
  m.ComputeClassWeights();
}

EpochReport TorchTrainer::RunEpoch(const std::function<void(int64_t, int64_t)>& on_step) {
  TrainerState& m = state_;
  const auto start = std::chrono::steady_clock::now();
  const int rows = m.meta.spec.rows, cols = m.meta.spec.cols;
  const int crop = m.options.crop_cols > 0 ? m.options.crop_cols : cols;
  std::vector<size_t> order(m.train.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::shuffle(order.begin(), order.end(), m.rng);
  const torch::Tensor weights = torch::tensor(std::vector<float>(m.class_weights.begin(), m.class_weights.end()));
  auto loss_fn = [&](const torch::Tensor& logits, const torch::Tensor& target) {
    return torch::nn::functional::cross_entropy(
        logits, target, torch::nn::functional::CrossEntropyFuncOptions().weight(weights).ignore_index(kIgnore));
  };
  const int64_t steps = (static_cast<int64_t>(order.size()) + m.options.batch_size - 1) / m.options.batch_size;
  double loss_sum = 0;
  int64_t loss_count = 0;
  std::uniform_int_distribution<int64_t> start_dist(0, cols - 1);
  std::bernoulli_distribution flip_dist(0.5);
  for (int64_t s = 0; s < steps; ++s) {
    const size_t first = static_cast<size_t>(s * m.options.batch_size);
    const int64_t b = static_cast<int64_t>(std::min<size_t>(m.options.batch_size, order.size() - first));
    torch::Tensor input = torch::empty({b, kRangeChannels, rows, crop});
    torch::Tensor target = torch::empty({b, rows, crop}, torch::kInt64);
    for (int64_t k = 0; k < b; ++k) {
      const int64_t crop_start = crop == cols ? 0 : start_dist(m.rng);
      const bool mirror = m.options.flip && flip_dist(m.rng);
      m.FillSlot(m.Augmented(m.train[order[first + k]]), crop_start, mirror, crop, input[k].data_ptr<float>(),
                 target[k].data_ptr<int64_t>());
    }
    for (auto& group : m.optimizer->param_groups()) {
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(m.LearningRate());
    }
    m.optimizer->zero_grad();
    const std::vector<torch::Tensor> out = m.net->forward(input);
    torch::Tensor loss = loss_fn(out[0], target);
    for (size_t a = 1; a < out.size(); ++a) loss = loss + m.options.aux_weight * loss_fn(out[a], target);
    loss.backward();
    m.optimizer->step();
    const double value = loss.item<double>();
    if (std::isfinite(value)) {
      loss_sum += value;
      ++loss_count;
    }
    ++m.step;
    if (on_step) on_step(s + 1, steps);
  }
  ++m.epoch;
  EpochReport r = m.Validate();
  r.epoch = m.epoch;
  r.steps = steps;
  r.train_loss = loss_count > 0 ? loss_sum / double(loss_count) : std::numeric_limits<double>::quiet_NaN();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (std::isfinite(r.val_miou) && r.val_miou > m.best_miou) m.best_miou = r.val_miou;
  return r;
}

void TorchTrainer::SaveModel(const std::string& path, const nlohmann::json& training) const {
  RangeModelMeta meta = state_.meta;
  meta.training = training;
  RangeNet net = state_.net;  // a holder: shares the module
  SaveRangeModel(path, net, meta);
}

void TorchTrainer::SaveCheckpoint(const std::string& path) const {
  const TrainerState& m = state_;
  WriteFileViaRename(path, [&](const std::string& tmp) {
    torch::serialize::OutputArchive archive, model, optimizer;
    m.net->save(model);
    m.optimizer->save(optimizer);
    std::ostringstream rng;
    rng << m.rng;
    archive.write("model", model);
    archive.write("optimizer", optimizer);
    archive.write("meta", c10::IValue(MetaToJson(m.meta).dump()));
    archive.write("epoch", c10::IValue(static_cast<int64_t>(m.epoch)));
    archive.write("step", c10::IValue(m.step));
    archive.write("best_miou", c10::IValue(m.best_miou));
    archive.write("rng", c10::IValue(rng.str()));
    archive.save_to(tmp);
  });
}

void TorchTrainer::LoadCheckpoint(const std::string& path) {
  TrainerState& m = state_;
  try {
    torch::serialize::InputArchive archive, model, optimizer;
    archive.load_from(path);
    c10::IValue meta, epoch, step, best, rng;
    archive.read("meta", meta);
    const RangeModelMeta saved = MetaFromJson(nlohmann::json::parse(meta.toStringRef()), path);
    if (!(saved.spec == m.meta.spec) || !(saved.shape == m.meta.shape)) {
      throw Error(path + ": checkpoint is for a " + saved.spec.Describe() + " network, not " + m.meta.spec.Describe());
    }
    archive.read("model", model);
    archive.read("optimizer", optimizer);
    archive.read("epoch", epoch);
    archive.read("step", step);
    archive.read("best_miou", best);
    archive.read("rng", rng);
    m.net->load(model);
    m.optimizer->load(optimizer);
    m.epoch = static_cast<int>(epoch.toInt());
    m.step = step.toInt();
    m.best_miou = best.toDouble();
    std::istringstream in(rng.toStringRef());
    in >> m.rng;
    // The statistics the checkpoint was trained with, not recomputed ones.
    m.meta.mean = saved.mean;
    m.meta.stddev = saved.stddev;
  } catch (const c10::Error&) {
    throw Error(path + ": not a training checkpoint of this network");
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": bad checkpoint description: " + e.what());
  }
}

}  // namespace

std::unique_ptr<NetworkTrainer> NewTorchTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                                                std::vector<TrainingScan> train,
                                                const std::vector<TrainingScan>& val) {
  return std::make_unique<TorchTrainer>(options, meta, std::move(train), val);
}

}  // namespace forestinv::segment
