#pragma once
// Saving and loading a range-image model (weights + RangeModelMeta) and
// turning a range image into the network's input tensor. Inside the libtorch plugin only.
#include <torch/torch.h>

#include <functional>
#include <string>

#include "forestinv/segment/range_model.hpp"
#include "forestinv/segment_torch/range_net.hpp"

namespace forestinv::segment {

// Calls write(tmp) for a temporary file beside `path`, then renames it to
// `path`: a crash never leaves half a file. libtorch and file-system errors
// become Error naming `path`.
void WriteFileViaRename(const std::string& path, const std::function<void(const std::string&)>& write);

// What NetworkBackend::ReadMeta and WriteInitialModel do (range_model.hpp's
// ReadRangeModelMeta / WriteInitialModel reach them through the plugin).
RangeModelMeta ReadRangeModelMetaFile(const std::string& path);
void WriteInitialModelFile(const std::string& path, const RangeModelMeta& meta, uint64_t seed);

// Written through WriteFileViaRename.
void SaveRangeModel(const std::string& path, RangeNet& net, const RangeModelMeta& meta);
// The network in eval mode. Throws Error naming the path (see ReadRangeModelMeta)
// or when the weights do not fit the described network.
RangeNet LoadRangeModel(const std::string& path, RangeModelMeta* meta);

// (kRangeChannels, rows, cols): channels normalised with the meta's statistics
// and zero in empty pixels; the mask channel as it is.
torch::Tensor NormalisedInput(const RangeImage& image, const RangeModelMeta& meta);

}  // namespace forestinv::segment
