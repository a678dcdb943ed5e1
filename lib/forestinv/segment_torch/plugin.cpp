// The plugin's entry point: the one symbol libforestinv_torch.so exports.
#include "forestinv/core/plugin.hpp"
#include "forestinv/segment_torch/range_model_file.hpp"
#include "forestinv/segment_torch/torch_backend.hpp"

namespace forestinv::segment {
namespace {

class TorchNetworkBackend final : public NetworkBackend {
 public:
  RangeModelMeta ReadMeta(const std::string& path) const override { return ReadRangeModelMetaFile(path); }

  void WriteInitialModel(const std::string& path, const RangeModelMeta& meta, uint64_t seed) const override {
    WriteInitialModelFile(path, meta, seed);
  }

  std::unique_ptr<PixelClassifier> OpenModel(const std::string& path, int threads) const override {
    return OpenTorchClassifier(path, threads);
  }

  std::unique_ptr<NetworkTrainer> NewTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                                             std::vector<TrainingScan> train,
                                             const std::vector<TrainingScan>& val) const override {
    return NewTorchTrainer(options, meta, std::move(train), val);
  }
};

}  // namespace
}  // namespace forestinv::segment

extern "C" __attribute__((visibility("default"))) const void* forestinv_torch_backend(int abi) {
  using namespace forestinv::segment;
  return forestinv::PluginBackend<NetworkBackend, TorchNetworkBackend>(abi, kNetworkBackendAbi);
}
