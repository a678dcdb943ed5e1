#include "forestinv/segment/range_segmenter.hpp"

#include <malloc.h>

#include <mutex>

#include "forestinv/core/semantic_class.hpp"
#include "forestinv/segment/network_backend.hpp"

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
  std::unique_ptr<PixelClassifier> model;
  RangeSegmenterOptions options;
};

RangeSegmenter::RangeSegmenter(const std::string& model_path, const RangeSegmenterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  TuneAllocatorForNetworks();
  impl_->options = options;
  impl_->model = TorchBackend().OpenModel(model_path, std::max(1, options.threads));
}

RangeSegmenter::~RangeSegmenter() = default;
RangeSegmenter::RangeSegmenter(RangeSegmenter&&) noexcept = default;
RangeSegmenter& RangeSegmenter::operator=(RangeSegmenter&&) noexcept = default;

const RangeModelMeta& RangeSegmenter::meta() const { return impl_->model->meta(); }

ScanLabels RangeSegmenter::Label(const PointCloud& scan) const {
  ScanLabels out;
  const size_t n = scan.size();
  if (n < impl_->options.min_points) {
    out.label.assign(n, static_cast<uint8_t>(SemanticClass::kOther));
    out.confidence.assign(n, 0.0f);
    out.too_few_points = true;
    return out;
  }
  const RangeModelMeta& meta = impl_->model->meta();
  const RangeImage image = ProjectScan(scan, meta.spec);
  std::vector<int8_t> pixel_class;
  std::vector<float> pixel_confidence;
  impl_->model->Classify(image, &pixel_class, &pixel_confidence);
  const PointClasses classes =
      BackProject(image, pixel_class, pixel_confidence, meta.shape.num_classes, impl_->options.back_project);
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
