#pragma once
// Semantic classes ↔ ASPRS LAS classification codes (LAS 1.4 R15, table 17),
// for labelled maps written as LAS and for LAS maps whose classes are read
// back as labels. Trunks have no ASPRS code; forestinv uses 64, the first
// "user definable" code of point formats 6–10, and documents it in
// data/README.md.
#include <cstdint>

#include "forestinv/core/semantic_class.hpp"

namespace forestinv::io {

inline constexpr uint8_t kLasNeverClassified = 0;
inline constexpr uint8_t kLasUnclassified = 1;
inline constexpr uint8_t kLasGround = 2;
inline constexpr uint8_t kLasLowVegetation = 3;
inline constexpr uint8_t kLasMediumVegetation = 4;
inline constexpr uint8_t kLasHighVegetation = 5;
inline constexpr uint8_t kLasTrunk = 64;
// Foliage lower than this above the ground is "medium vegetation" (4), higher
// is "high vegetation" (5); ASPRS leaves the split to the producer.
inline constexpr double kLasHighVegetationMinHeightM = 2.0;

// The LAS code of a class; `height_m` (NaN when unknown) splits foliage into
// medium and high vegetation.
uint8_t LasClassFromSemantic(SemanticClass c, double height_m);

// The class a LAS code stands for: 2 ground; 3, 4, 5 foliage; 64 trunk; 0 and
// 1 unlabelled; every other code (buildings, noise, water, ...) other.
SemanticClass SemanticFromLasClass(uint8_t code);

}  // namespace forestinv::io
