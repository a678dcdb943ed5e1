#pragma once
// Insertion order for incremental Delaunay construction: a biased randomized
// insertion order (BRIO, Amenta, Choi & Rote 2003) whose rounds are each sorted
// along a Hilbert curve. Randomness between rounds keeps the expected work of
// Bowyer–Watson low; spatial coherence inside a round keeps every point-location
// walk short (consecutive points are neighbours).
#include <cstdint>
#include <vector>

#include "forestinv/dem/exact_predicates.hpp"

namespace forestinv::dem {

// Position of (x, y) along a Hilbert curve over a 2^order × 2^order grid;
// x and y must be in [0, 2^order), order ≤ 31.
uint64_t HilbertIndex(uint32_t x, uint32_t y, int order);

// A permutation of [0, points.size()): rounds of sizes ~n/2^k, …, n/4, n/2 (the
// smallest first), each sorted by Hilbert index. Deterministic for a seed.
std::vector<uint32_t> BrioOrder(const std::vector<GridPoint>& points, uint64_t seed);

}  // namespace forestinv::dem
