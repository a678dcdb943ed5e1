#pragma once
// Seeded randomness for scene generation. Every random object (a tree, a
// shrub, the placement process) gets its own engine seeded from
// (scene seed, stream, index), so what one object draws never depends on how
// many draws another made or on the thread that built it. Uniform and normal
// variates are computed here from the raw 64-bit engine output rather than
// with <random>'s distributions, whose algorithms differ between standard
// libraries: the same seed gives the same forest with any toolchain.
#include <cmath>
#include <cstdint>
#include <random>

namespace forestinv::sim {

// Streams keep the engines of different kinds of objects apart.
enum class SceneStream : uint64_t {
  kTerrain = 1,
  kPlacement = 2,
  kTree = 3,
  kShrub = 4,
  kSapling = 5,
  kGrass = 6,
  kLog = 7,
  kRock = 8,
  kUnderstoryLayout = 9,
};

// SplitMix64 finaliser (Steele et al. 2014): a bijective 64-bit mix, so nearby
// inputs give unrelated seeds.
inline uint64_t MixSeed(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class SceneRng {
 public:
  SceneRng(uint64_t seed, SceneStream stream, uint64_t index)
      : engine_(MixSeed(MixSeed(seed ^ MixSeed(static_cast<uint64_t>(stream))) + index)) {}

  uint64_t Bits() { return engine_(); }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n); n > 0. The modulo bias is below 2^-40 for the
  // counts used here.
  uint64_t Index(uint64_t n) { return engine_() % n; }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal by Box–Muller; the second variate is kept for the next call.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // A count with mean `mean` that keeps the mean exact for small values:
  // floor(mean) plus one with probability frac(mean).
  int64_t Count(double mean) {
    const double f = std::floor(mean);
    return static_cast<int64_t>(f) + (Bernoulli(mean - f) ? 1 : 0);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace forestinv::sim
