#pragma once
// The libtorch half of the range-image network, behind an interface.
//
// libtorch costs every process that links it ~1.3 s of CPU at start-up
// (relocating and registering thousands of operators), which `forestinv
// --help`, every geometric run and every test would pay for a network most of
// them never run. So the code that touches torch (lib/forestinv/segment_torch/)
// is built as a plugin, libforestinv_torch.so, that TorchBackend() loads the
// first time a network is opened or trained. Everything here is torch-free.
#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/config/train_seg_options.hpp"
#include "forestinv/segment/range_image.hpp"
#include "forestinv/segment/range_model.hpp"

namespace forestinv::segment {

struct TrainingScan;
struct EpochReport;

// A loaded model in eval mode.
class PixelClassifier {
 public:
  virtual ~PixelClassifier() = default;
  virtual const RangeModelMeta& meta() const = 0;
  // Per pixel of `image` (which must have the model's size): the most probable
  // class index (0 .. classes−1; −1 for empty pixels) and its probability.
  virtual void Classify(const RangeImage& image, std::vector<int8_t>* pixel_class,
                        std::vector<float>* pixel_confidence) const = 0;
};

// The training loop (see RangeNetTrainer, which checks the inputs first).
class NetworkTrainer {
 public:
  virtual ~NetworkTrainer() = default;
  virtual int epochs_done() const = 0;
  virtual double best_val_miou() const = 0;
  virtual const std::array<float, 4>& class_weights() const = 0;
  virtual EpochReport RunEpoch(const std::function<void(int64_t, int64_t)>& on_step) = 0;
  virtual void SaveModel(const std::string& path, const nlohmann::json& training) const = 0;
  virtual void SaveCheckpoint(const std::string& path) const = 0;
  virtual void LoadCheckpoint(const std::string& path) = 0;
};

class NetworkBackend {
 public:
  virtual ~NetworkBackend() = default;
  // Errors name the path: missing, not a model, a model for another class set or input.
  virtual RangeModelMeta ReadMeta(const std::string& path) const = 0;
  virtual void WriteInitialModel(const std::string& path, const RangeModelMeta& meta, uint64_t seed) const = 0;
  // `threads`: intra-op threads of the network (process-wide in libtorch).
  virtual std::unique_ptr<PixelClassifier> OpenModel(const std::string& path, int threads) const = 0;
  virtual std::unique_ptr<NetworkTrainer> NewTrainer(const config::TrainSegOptions& options,
                                                     const RangeModelMeta& meta, std::vector<TrainingScan> train,
                                                     const std::vector<TrainingScan>& val) const = 0;
};

// Bumped whenever the classes above (or the structs they pass) change, so a
// stale plugin from another build is refused instead of crashing.
inline constexpr int kNetworkBackendAbi = 1;
// The plugin's one exported symbol: extern "C" const void* <this>(int abi), a
// NetworkBackend*, or nullptr when `abi` is not the plugin's own.
inline constexpr const char* kNetworkBackendEntry = "forestinv_torch_backend";
inline constexpr const char* kNetworkPluginFile = "libforestinv_torch.so";

// Loads the plugin once (thread-safe; core/plugin.hpp says where it looks).
// Throws Error naming every place it looked when it is missing, and dlerror()'s
// reason when it does not load.
const NetworkBackend& TorchBackend();

}  // namespace forestinv::segment
