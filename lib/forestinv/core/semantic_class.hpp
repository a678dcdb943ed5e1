#pragma once
// The semantic classes shared by the simulator, segmentation, fusion and
// evaluation. Values are stable: they are stored in files (label fields,
// label topics) and in the segmentation network's output layer.
#include <cstdint>

namespace forestinv {

enum class SemanticClass : uint8_t {
  kUnlabelled = 0,  // no return / not known
  kGround = 1,      // bare soil, litter, grass below ~10 cm
  kTrunk = 2,       // stems and branches thicker than ~5 cm
  kFoliage = 3,     // leaves, needles, twigs, shrubs, saplings, tall grass
  kOther = 4,       // rocks, fallen logs, the sensor platform, anything else
};
inline constexpr int kNumSemanticClasses = 5;

inline const char* SemanticClassName(SemanticClass c) {
  switch (c) {
    case SemanticClass::kUnlabelled: return "unlabelled";
    case SemanticClass::kGround: return "ground";
    case SemanticClass::kTrunk: return "trunk";
    case SemanticClass::kFoliage: return "foliage";
    case SemanticClass::kOther: return "other";
  }
  return "?";
}

}  // namespace forestinv
