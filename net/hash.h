#pragma once
// The 32-bit mixer of the dropout masks (shaders/dropout.comp computes the same), shared by the engine, which
// derives each layer's mask seed from the run's seed, and by its CPU twin (net/reference/dropout.h).
#include <cstdint>

namespace sppnet::net {

// lowbias32 (Chris Wellons' hash-prospector): a cheap 32-bit mixer with good avalanche, easy to write in GLSL.
inline uint32_t hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// The dropout mask seed of layer `layer` in a run seeded `seed`.
inline uint32_t dropout_layer_seed(uint64_t seed, uint32_t layer) {
  return hash32(uint32_t(seed) ^ hash32(uint32_t(seed >> 32) + layer));
}

}  // namespace sppnet::net
