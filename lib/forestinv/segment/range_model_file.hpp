#pragma once
// Saving and loading a range-image model (weights + RangeModelMeta) and
// turning a range image into the network's input tensor. Internal: libtorch.
#include <torch/torch.h>

#include <functional>
#include <string>

#include "forestinv/segment/range_model.hpp"
#include "forestinv/segment/range_net.hpp"

namespace forestinv::segment {

// Calls write(tmp) for a temporary file beside `path`, then renames it to
// `path`: a crash never leaves half a file. libtorch and file-system errors
// become Error naming `path`.
void WriteFileViaRename(const std::string& path, const std::function<void(const std::string&)>& write);

// Written through WriteFileViaRename.
void SaveRangeModel(const std::string& path, RangeNet& net, const RangeModelMeta& meta);
// The network in eval mode. Throws Error naming the path (see ReadRangeModelMeta)
// or when the weights do not fit the described network.
RangeNet LoadRangeModel(const std::string& path, RangeModelMeta* meta);

// (kRangeChannels, rows, cols): channels normalised with the meta's statistics
// and zero in empty pixels; the mask channel as it is.
torch::Tensor NormalisedInput(const RangeImage& image, const RangeModelMeta& meta);

}  // namespace forestinv::segment
