#pragma once
// Inside the plugin: the factories NetworkBackend (segment/network_backend.hpp)
// hands out.
#include <memory>
#include <string>
#include <vector>

#include "forestinv/segment/network_backend.hpp"
#include "forestinv/segment/range_trainer.hpp"

namespace forestinv::segment {

std::unique_ptr<PixelClassifier> OpenTorchClassifier(const std::string& path, int threads);

// Inputs already checked by RangeNetTrainer.
std::unique_ptr<NetworkTrainer> NewTorchTrainer(const config::TrainSegOptions& options, const RangeModelMeta& meta,
                                                std::vector<TrainingScan> train,
                                                const std::vector<TrainingScan>& val);

}  // namespace forestinv::segment
