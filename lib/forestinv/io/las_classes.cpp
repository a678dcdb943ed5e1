#include "forestinv/io/las_classes.hpp"

#include <cmath>

namespace forestinv::io {

uint8_t LasClassFromSemantic(SemanticClass c, double height_m) {
  switch (c) {
    case SemanticClass::kUnlabelled: return kLasNeverClassified;
    case SemanticClass::kGround: return kLasGround;
    case SemanticClass::kTrunk: return kLasTrunk;
    case SemanticClass::kFoliage:
      return std::isfinite(height_m) && height_m < kLasHighVegetationMinHeightM ? kLasMediumVegetation
                                                                                 : kLasHighVegetation;
    case SemanticClass::kOther: return kLasUnclassified;
  }
  return kLasNeverClassified;
}

SemanticClass SemanticFromLasClass(uint8_t code) {
  switch (code) {
    case kLasNeverClassified:
    case kLasUnclassified: return SemanticClass::kUnlabelled;
    case kLasGround: return SemanticClass::kGround;
    case kLasLowVegetation:
    case kLasMediumVegetation:
    case kLasHighVegetation: return SemanticClass::kFoliage;
    case kLasTrunk: return SemanticClass::kTrunk;
    default: return SemanticClass::kOther;
  }
}

}  // namespace forestinv::io
