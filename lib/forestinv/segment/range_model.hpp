#pragma once
// What a range-image model file holds besides the weights: the projection it
// was trained on, the network's size, the input statistics, its classes and
// how it was trained. This header needs no libtorch: the stage and the CLI
// check a model before anything loads the network.
//
// The file is a libtorch archive (torch::serialize) with the weights under
// their module names and this description as JSON under "forestinv_meta".
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/segment/range_image.hpp"
#include "forestinv/segment/range_net_shape.hpp"

namespace forestinv::segment {

inline constexpr const char* kRangeModelFormat = "forestinv-range-net";
inline constexpr int kRangeModelVersion = 1;

// The network's outputs in order: output k is SemanticClass k + 1.
const std::vector<std::string>& RangeNetClasses();

struct RangeModelMeta {
  std::string sensor;  // the sensor it was trained for: "mid360", "vlp16", "os1-64"
  RangeImageSpec spec;
  RangeNetShape shape;
  // Per-channel statistics of the training images' filled pixels; the mask
  // channel is left as it is (mean 0, std 1).
  std::array<float, kRangeChannels> mean{};
  std::array<float, kRangeChannels> stddev{1, 1, 1, 1, 1, 1};
  std::vector<std::string> classes = RangeNetClasses();
  nlohmann::json training = nlohmann::json::object();  // command, data, epochs, validation figures
};

nlohmann::json MetaToJson(const RangeModelMeta& meta);
// Throws Error prefixed by `where` when the format, version, classes or sizes
// are not ones this build can run.
RangeModelMeta MetaFromJson(const nlohmann::json& json, const std::string& where);

// Reads only the description. Throws Error naming the path when it is missing,
// not a model file, or a model for another class set or input.
RangeModelMeta ReadRangeModelMeta(const std::string& path);

// A model with freshly initialised (seeded) weights: what training starts
// from. For speed benchmarks and tests of the file checks, not for labelling.
void WriteInitialModel(const std::string& path, const RangeModelMeta& meta, uint64_t seed);

}  // namespace forestinv::segment
