#include "forestinv/segment/range_segmenter.hpp"

#include <malloc.h>
#include <torch/torch.h>

#include <mutex>

#include "forestinv/core/error.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/range_model_file.hpp"

namespace forestinv::segment {

void TuneAllocatorForNetworks() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 256 << 20);
  });
}

struct RangeSegmenter::Impl {
  RangeModelMeta meta;
  RangeNet net{nullptr};
  RangeSegmenterOptions options;
};

RangeSegmenter::RangeSegmenter(const std::string& model_path, const RangeSegmenterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  TuneAllocatorForNetworks();
  impl_->options = options;
  impl_->net = LoadRangeModel(model_path, &impl_->meta);
  torch::set_num_threads(std::max(1, options.threads));
}

RangeSegmenter::~RangeSegmenter() = default;
RangeSegmenter::RangeSegmenter(RangeSegmenter&&) noexcept = default;
RangeSegmenter& RangeSegmenter::operator=(RangeSegmenter&&) noexcept = default;

const RangeModelMeta& RangeSegmenter::meta() const { return impl_->meta; }

ScanLabels RangeSegmenter::Label(const PointCloud& scan) const {
  ScanLabels out;
  const size_t n = scan.size();
  if (n < impl_->options.min_points) {
    out.label.assign(n, static_cast<uint8_t>(SemanticClass::kOther));
    out.confidence.assign(n, 0.0f);
    out.too_few_points = true;
    return out;
  }
  const RangeImage image = ProjectScan(scan, impl_->meta.spec);
  const size_t pixels = image.Pixels();
  std::vector<int8_t> pixel_class(pixels, -1);
  std::vector<float> pixel_confidence(pixels, 0.0f);
  {
    torch::InferenceMode guard;
    const torch::Tensor input = NormalisedInput(image, impl_->meta).unsqueeze(0);
    const torch::Tensor logits = impl_->net->forward(input)[0][0];  // (classes, H, W)
    const auto [probability, cls] = torch::softmax(logits, 0).max(0);
    const torch::Tensor p = probability.contiguous(), c = cls.to(torch::kInt8).contiguous();
    const float* pp = p.data_ptr<float>();
    const int8_t* cp = c.data_ptr<int8_t>();
    for (size_t px = 0; px < pixels; ++px) {
      if (image.winner[px] < 0) continue;
      pixel_class[px] = cp[px];
      pixel_confidence[px] = pp[px];
    }
  }
  const PointClasses classes = BackProject(image, pixel_class, pixel_confidence, impl_->meta.shape.num_classes,
                                           impl_->options.back_project);
  out.label.resize(n);
  out.confidence = classes.confidence;
  for (size_t i = 0; i < n; ++i) {
    // Output k is SemanticClass k + 1; a point no pixel vouched for is "other".
    out.label[i] = classes.cls[i] < 0 ? static_cast<uint8_t>(SemanticClass::kOther)
                                      : static_cast<uint8_t>(classes.cls[i] + 1);
  }
  return out;
}

}  // namespace forestinv::segment
