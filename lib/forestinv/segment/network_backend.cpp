#include "forestinv/segment/network_backend.hpp"

#include "forestinv/core/plugin.hpp"

namespace forestinv::segment {

const NetworkBackend& TorchBackend() {
  static LazyPlugin<NetworkBackend> plugin(kNetworkPluginFile, kNetworkBackendEntry, kNetworkBackendAbi,
                                           "the range-image network");
  return plugin.Get();
}

// range_model.hpp's file functions live in the plugin: the archive is libtorch's.
RangeModelMeta ReadRangeModelMeta(const std::string& path) { return TorchBackend().ReadMeta(path); }

void WriteInitialModel(const std::string& path, const RangeModelMeta& meta, uint64_t seed) {
  TorchBackend().WriteInitialModel(path, meta, seed);
}

}  // namespace forestinv::segment
