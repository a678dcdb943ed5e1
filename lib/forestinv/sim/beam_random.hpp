#pragma once
// Counter-based random numbers for the survey simulation: every draw is a
// pure function of (seed, frame, beam, stream), so a beam's noise does not
// depend on which thread traces it or in which order — the property that
// makes the simulated survey byte-identical for any thread count.
#include <cmath>
#include <cstdint>

namespace forestinv::sim {

class BeamRandom {
 public:
  BeamRandom(uint64_t seed, int64_t frame_index, int64_t beam_index)
      : key_(Mix(Mix(Mix(seed) ^ static_cast<uint64_t>(frame_index)) ^
                 (static_cast<uint64_t>(beam_index) * 0x9E3779B97F4A7C15ull))) {}

  // Uniform in [0, 1) for draw `stream` (each use in a beam has its own).
  double Uniform(uint32_t stream) const {
    // The top 53 bits fill a double's mantissa exactly.
    return static_cast<double>(Bits(stream) >> 11) * 0x1.0p-53;
  }

  // Standard normal by Box–Muller from streams `stream` and `stream + 1`.
  double Normal(uint32_t stream) const {
    const double u1 = 1.0 - Uniform(stream);  // (0, 1]: log stays finite
    const double u2 = Uniform(stream + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  // SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective mix whose
  // outputs for consecutive inputs pass BigCrush.
  static uint64_t Mix(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t Bits(uint32_t stream) const { return Mix(key_ + stream * 0xD1B54A32D192ED03ull); }

  uint64_t key_;
};

}  // namespace forestinv::sim
