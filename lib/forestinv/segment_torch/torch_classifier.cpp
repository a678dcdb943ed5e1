// The PixelClassifier of the plugin: one forward pass per range image.
#include "forestinv/segment_torch/torch_backend.hpp"

#include <torch/torch.h>

#include "forestinv/core/error.hpp"
#include "forestinv/segment_torch/range_model_file.hpp"

namespace forestinv::segment {
namespace {

class TorchClassifier final : public PixelClassifier {
 public:
  explicit TorchClassifier(const std::string& path) { net_ = LoadRangeModel(path, &meta_); }

  const RangeModelMeta& meta() const override { return meta_; }

  void Classify(const RangeImage& image, std::vector<int8_t>* pixel_class,
                std::vector<float>* pixel_confidence) const override {
    const size_t pixels = image.Pixels();
    pixel_class->assign(pixels, -1);
    pixel_confidence->assign(pixels, 0.0f);
    torch::InferenceMode guard;
    const torch::Tensor input = NormalisedInput(image, meta_).unsqueeze(0);
    const torch::Tensor logits = net_->forward(input)[0][0];  // (classes, H, W)
    const auto [probability, cls] = torch::softmax(logits, 0).max(0);
    const torch::Tensor p = probability.contiguous(), c = cls.to(torch::kInt8).contiguous();
    const float* pp = p.data_ptr<float>();
    const int8_t* cp = c.data_ptr<int8_t>();
    for (size_t px = 0; px < pixels; ++px) {
      if (image.winner[px] < 0) continue;
      (*pixel_class)[px] = cp[px];
      (*pixel_confidence)[px] = pp[px];
    }
  }

 private:
  RangeModelMeta meta_;
  // forward() is not const in libtorch; eval mode + InferenceMode change no state.
  mutable RangeNet net_{nullptr};
};

}  // namespace

std::unique_ptr<PixelClassifier> OpenTorchClassifier(const std::string& path, int threads) {
  auto classifier = std::make_unique<TorchClassifier>(path);
  torch::set_num_threads(std::max(1, threads));
  return classifier;
}

}  // namespace forestinv::segment
