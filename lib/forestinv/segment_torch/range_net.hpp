#pragma once
// The range-image network: a reduced SqueezeSegV3 (Xu et al. 2020) with
// Efficient Local Attention (ELA, Xu & Wan 2024) after each encoder stage, as
// in the paper's semantic module, sized for a 2-core CPU (see
// ../shared/notes/segmentation-on-cpu.md for the measurements behind it):
//
//   stem    1×1 conv, 6 → w0
//   stage 1 SAC-ISK block (spatially-adaptive convolution: a 7×7 conv of the
//           point coordinates gates every input channel at each of the 9
//           kernel positions) + ELA, full resolution
//   stage 2..4  3×3 stride (1, 2) conv + residual block + ELA, widths w1..w3;
//           only the width (azimuth) is halved: a range image has few rows
//   decoder nearest upsampling along the width, 1×1 conv to the skip's width,
//           add the skip, 3×3 conv; a 1×1 head per class
//   aux     during training, 1×1 heads on the two coarser decoder outputs
//           (multi-layer supervision, as SqueezeSegV3 trains)
//
// Inside the libtorch plugin (lib/forestinv/segment_torch) only: it includes
// libtorch, which the rest of forestinv must not load (network_backend.hpp).
#include <torch/torch.h>

#include <vector>

#include "forestinv/segment/range_net_shape.hpp"

namespace forestinv::segment {

// ELA: strip-pool along W and along H, a shared depthwise 1-D conv (k = 7),
// group norm and a sigmoid give one gate per row and one per column, whose
// product reweights the feature map: x · σ(GN(conv(mean_W x))) · σ(GN(conv(mean_H x))).
class ElaImpl : public torch::nn::Module {
 public:
  explicit ElaImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv1d conv_{nullptr};
  torch::nn::GroupNorm norm_{nullptr};
};
TORCH_MODULE(Ela);

// SAC-ISK: features unfolded to 3×3 neighbourhoods (9·C channels), each gated
// by an attention computed from the pixel coordinates (xyz), so a kernel can
// ignore neighbours that are close in the image but far in space (a trunk's
// edge against the background); a 1×1 conv mixes them back to C; residual.
class SacBlockImpl : public torch::nn::Module {
 public:
  explicit SacBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& xyz);

 private:
  int channels_;
  torch::nn::Conv2d attention_{nullptr};
  torch::nn::BatchNorm2d attention_bn_{nullptr};
  torch::nn::Conv2d mix_{nullptr};
  torch::nn::BatchNorm2d mix_bn_{nullptr};
  torch::nn::Conv2d out_{nullptr};
  torch::nn::BatchNorm2d out_bn_{nullptr};
};
TORCH_MODULE(SacBlock);

// conv3×3-BN-ReLU-conv3×3-BN + identity, ReLU.
class ResBlockImpl : public torch::nn::Module {
 public:
  explicit ResBlockImpl(int channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr}, bn2_{nullptr};
};
TORCH_MODULE(ResBlock);

class RangeNetImpl : public torch::nn::Module {
 public:
  explicit RangeNetImpl(const RangeNetShape& shape);
  // x: (B, in_channels, H, W) normalised, with the raw xyz in channels 0..2
  // scaled alike. Returns the logits (B, classes, H, W); in training mode
  // followed by the aux logits, upsampled to (H, W).
  std::vector<torch::Tensor> forward(const torch::Tensor& x);
  const RangeNetShape& shape() const { return shape_; }

 private:
  torch::nn::Sequential Down(int in, int out);
  torch::nn::Sequential Up(int in, int out);

  RangeNetShape shape_;
  torch::nn::Sequential stem_{nullptr};
  SacBlock sac_{nullptr};
  std::vector<Ela> ela_;
  std::vector<torch::nn::Sequential> down_;
  std::vector<ResBlock> res_;
  std::vector<torch::nn::Sequential> up_;   // 1×1 to the skip's width
  std::vector<torch::nn::Sequential> fuse_; // 3×3 after adding the skip
  torch::nn::Conv2d head_{nullptr};
  std::vector<torch::nn::Conv2d> aux_;
};
TORCH_MODULE(RangeNet);

}  // namespace forestinv::segment
