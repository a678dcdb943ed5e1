#include "forestinv/segment_torch/range_net.hpp"

#include <string>

namespace forestinv::segment {
namespace {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

nn::Conv2d Conv(int in, int out, int k, int stride_w = 1) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride({1, stride_w}).padding(k / 2).bias(false));
}

nn::Sequential ConvBnRelu(int in, int out, int k, int stride_w = 1) {
  return nn::Sequential(Conv(in, out, k, stride_w), nn::BatchNorm2d(out), nn::ReLU(nn::ReLUOptions(true)));
}

// Group norm needs the channels to divide into groups: up to 8 of them.
int Groups(int channels) {
  for (int g = 8; g > 1; --g) {
    if (channels % g == 0) return g;
  }
  return 1;
}

torch::Tensor UpsampleWidth(const torch::Tensor& x, int64_t width) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{x.size(2), width})
                               .mode(torch::kNearest));
}

}  // namespace

ElaImpl::ElaImpl(int channels) {
  conv_ = register_module(
      "conv", nn::Conv1d(nn::Conv1dOptions(channels, channels, 7).padding(3).groups(channels).bias(false)));
  norm_ = register_module("norm", nn::GroupNorm(nn::GroupNormOptions(Groups(channels), channels)));
}

torch::Tensor ElaImpl::forward(const torch::Tensor& x) {
  const int64_t b = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  const torch::Tensor along_h = x.mean(3);  // (B, C, H)
  const torch::Tensor along_w = x.mean(2);  // (B, C, W)
  const torch::Tensor gate_h = torch::sigmoid(norm_(conv_(along_h))).view({b, c, h, 1});
  const torch::Tensor gate_w = torch::sigmoid(norm_(conv_(along_w))).view({b, c, 1, w});
  return x * gate_h * gate_w;
}

SacBlockImpl::SacBlockImpl(int channels) : channels_(channels) {
  attention_ = register_module("attention", Conv(3, 9 * channels, 7));
  attention_bn_ = register_module("attention_bn", nn::BatchNorm2d(9 * channels));
  mix_ = register_module("mix", Conv(9 * channels, channels, 1));
  mix_bn_ = register_module("mix_bn", nn::BatchNorm2d(channels));
  out_ = register_module("out", Conv(channels, channels, 1));
  out_bn_ = register_module("out_bn", nn::BatchNorm2d(channels));
}

torch::Tensor SacBlockImpl::forward(const torch::Tensor& x, const torch::Tensor& xyz) {
  const int64_t b = x.size(0), h = x.size(2), w = x.size(3);
  const torch::Tensor gate = torch::sigmoid(attention_bn_(attention_(xyz)));
  const torch::Tensor neighbours = F::unfold(x, F::UnfoldFuncOptions({3, 3}).padding(1)).view({b, 9 * channels_, h, w});
  torch::Tensor y = torch::relu(mix_bn_(mix_(neighbours * gate)));
  y = out_bn_(out_(y));
  return torch::relu(y + x);
}

ResBlockImpl::ResBlockImpl(int channels) {
  conv1_ = register_module("conv1", Conv(channels, channels, 3));
  bn1_ = register_module("bn1", nn::BatchNorm2d(channels));
  conv2_ = register_module("conv2", Conv(channels, channels, 3));
  bn2_ = register_module("bn2", nn::BatchNorm2d(channels));
}

torch::Tensor ResBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1_(conv1_(x)));
  y = bn2_(conv2_(y));
  return torch::relu(y + x);
}

nn::Sequential RangeNetImpl::Down(int in, int out) { return ConvBnRelu(in, out, 3, 2); }
nn::Sequential RangeNetImpl::Up(int in, int out) { return ConvBnRelu(in, out, 1); }

RangeNetImpl::RangeNetImpl(const RangeNetShape& shape) : shape_(shape) {
  const auto& w = shape.widths;
  stem_ = register_module("stem", ConvBnRelu(shape.in_channels, w[0], 1));
  sac_ = register_module("sac", SacBlock(w[0]));
  for (int s = 1; s < 4; ++s) {
    down_.push_back(register_module("down" + std::to_string(s), Down(w[s - 1], w[s])));
    res_.push_back(register_module("res" + std::to_string(s), ResBlock(w[s])));
  }
  if (shape.ela) {
    for (int s = 0; s < 4; ++s) ela_.push_back(register_module("ela" + std::to_string(s), Ela(w[s])));
  }
  // Decoder level d (0 = coarsest) goes from width w[3 - d] to the skip w[2 - d].
  for (int d = 0; d < 3; ++d) {
    up_.push_back(register_module("up" + std::to_string(d), Up(w[3 - d], w[2 - d])));
    fuse_.push_back(register_module("fuse" + std::to_string(d), ConvBnRelu(w[2 - d], w[2 - d], 3)));
  }
  head_ = register_module("head", nn::Conv2d(nn::Conv2dOptions(w[0], shape.num_classes, 1)));
  for (int d = 0; d < 2; ++d) {
    aux_.push_back(register_module("aux" + std::to_string(d),
                                   nn::Conv2d(nn::Conv2dOptions(w[2 - d], shape.num_classes, 1))));
  }
}

std::vector<torch::Tensor> RangeNetImpl::forward(const torch::Tensor& x) {
  const torch::Tensor xyz = x.narrow(1, 0, 3);
  std::vector<torch::Tensor> skips;
  torch::Tensor y = sac_->forward(stem_->forward(x), xyz);
  if (!ela_.empty()) y = ela_[0]->forward(y);
  for (int s = 1; s < 4; ++s) {
    skips.push_back(y);
    y = res_[s - 1]->forward(down_[s - 1]->forward(y));
    if (!ela_.empty()) y = ela_[s]->forward(y);
  }
  std::vector<torch::Tensor> decoded;
  for (int d = 0; d < 3; ++d) {
    const torch::Tensor& skip = skips[2 - d];
    y = up_[d]->forward(UpsampleWidth(y, skip.size(3))) + skip;
    y = fuse_[d]->forward(y);
    decoded.push_back(y);
  }
  std::vector<torch::Tensor> out{head_(y)};
  if (is_training()) {
    for (int d = 0; d < 2; ++d) out.push_back(UpsampleWidth(aux_[d](decoded[d]), x.size(3)));
  }
  return out;
}

}  // namespace forestinv::segment
