#pragma once
// The synthesizer's random numbers: SplitMix64 with integer-defined uniforms and a table-driven normal, so that the
// same seed gives the same synthetic views on every machine and library (std::*_distribution algorithms differ
// between standard libraries).
#include <array>
#include <cmath>
#include <cstdint>

namespace sppnet::synth {

class SynthRandom {
 public:
  explicit SynthRandom(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }          // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  uint32_t below(uint32_t n) { return uint32_t((uint64_t(uint32_t(next() >> 32)) * n) >> 32); }  // [0, n)
  // A standard normal by Box–Muller on integer-defined uniforms (std::log/cos are correctly rounded enough that
  // results agree to the last bits across x86-64 libms; the views store float32 anyway).
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
};

// A fast standard normal for descriptor noise (millions per batch): 4096 quantiles of N(0, 1), indexed by 12
// random bits, five draws per 64-bit number. Coarse in the far tails (|z| ≤ 3.5), which uint8 descriptors cannot
// resolve anyway.
class NormalTable {
 public:
  static const NormalTable& get();
  float operator[](uint32_t i) const { return table_[i & 4095u]; }

 private:
  NormalTable();
  std::array<float, 4096> table_;
};

// Mixes several integers into one seed.
inline uint64_t mix_seed(uint64_t a, uint64_t b) {
  SynthRandom r(a ^ (b * 0xD1B54A32D192ED03ull));
  r.next();
  return r.next() ^ b;
}

}  // namespace sppnet::synth
