#include "forestinv/dem/spatial_order.hpp"

#include <algorithm>
#include <utility>

namespace forestinv::dem {

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): a tiny generator that is identical on
// every platform, unlike std::shuffle's distribution.
struct SplitMix64 {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) by rejection, so there is no modulo bias.
  uint64_t Below(uint64_t n) {
    const uint64_t limit = ~uint64_t{0} - (~uint64_t{0} % n);
    uint64_t r;
    do r = Next();
    while (r >= limit);
    return r % n;
  }
};

// Rounds are at most this small: below it, randomisation buys nothing.
constexpr size_t kSmallestRound = 64;
// Hilbert keys on a 2^16 grid over the points' box: finer than needed for order.
constexpr int kHilbertOrder = 16;

}  // namespace

uint64_t HilbertIndex(uint32_t x, uint32_t y, int order) {
  // Descend quadrant by quadrant from the coarsest level. At each level the
  // quadrant (by the current bit of x and y) contributes its rank along the
  // curve, 0..3 in the order lower-left, upper-left, upper-right, lower-right;
  // the sub-square is then mapped into the canonical orientation: the
  // lower-left quadrant is mirrored about the diagonal, the lower-right one
  // about the anti-diagonal, the upper two are only translated.
  uint64_t index = 0;
  for (int level = order - 1; level >= 0; --level) {
    const uint32_t side = uint32_t{1} << level;
    const bool right = (x & side) != 0, upper = (y & side) != 0;
    const uint64_t rank = upper ? (right ? 2 : 1) : (right ? 3 : 0);
    index = (index << 2) | rank;
    x &= side - 1;
    y &= side - 1;
    if (!upper) {
      if (right) {
        x = side - 1 - x;
        y = side - 1 - y;
      }
      std::swap(x, y);
    }
  }
  return index;
}

std::vector<uint32_t> BrioOrder(const std::vector<GridPoint>& points, uint64_t seed) {
  const size_t n = points.size();
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = static_cast<uint32_t>(i);
  SplitMix64 rng{seed};
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.Below(i)]);
  if (n == 0) return order;

  int64_t min_x = points[0].x, min_y = points[0].y, max_x = min_x, max_y = min_y;
  for (const GridPoint& p : points) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  const int64_t span = std::max<int64_t>({max_x - min_x, max_y - min_y, 1});
  const double scale = static_cast<double>((int64_t{1} << kHilbertOrder) - 1) / static_cast<double>(span);
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  for (size_t i = 0; i < n; ++i) {
    const GridPoint& p = points[order[i]];
    const auto hx = static_cast<uint32_t>(static_cast<double>(p.x - min_x) * scale);
    const auto hy = static_cast<uint32_t>(static_cast<double>(p.y - min_y) * scale);
    keyed[i] = {HilbertIndex(hx, hy, kHilbertOrder), order[i]};
  }
  // Round boundaries: the last half of the shuffled sequence is the last round,
  // the half of what remains before it the one before, and so on.
  size_t end = n;
  while (end > 0) {
    const size_t begin = end <= kSmallestRound ? 0 : end / 2;
    std::sort(keyed.begin() + static_cast<std::ptrdiff_t>(begin), keyed.begin() + static_cast<std::ptrdiff_t>(end));
    end = begin;
  }
  for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace forestinv::dem
