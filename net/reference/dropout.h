#pragma once
// CPU twin of shaders/dropout.comp. The mask is a pure function of (seed, step, index), so the
// shader recomputes it bit-exactly in the backward pass instead of storing it, and a run reproduces from its seed.
#include <cstddef>
#include <cstdint>

#include "net/hash.h"

namespace sppnet::net::reference {

using net::hash32;

// Keep unit `index` of training step `step`? u is the top 24 bits of the hash as a float in [0, 1), exact in
// float32 so CPU and GPU agree; drop with probability p.
inline bool dropout_keep(uint32_t seed, uint32_t step, uint32_t index, float p) {
  const uint32_t h = hash32((index * 0x9E3779B1U) ^ hash32(seed ^ (step * 0x85EBCA77U)));
  const float u = float(h >> 8) * (1.0f / 16777216.0f);
  return u >= p;
}

// Inverted dropout: kept units are scaled by 1/(1 − p) so inference needs no rescaling. Element i takes mask
// index offset + i (a data-parallel rank's slice of the global batch starts at its offset).
template <class T>
void dropout_forward(size_t n, const T* x, uint32_t seed, uint32_t step, float p, T* y, uint32_t offset = 0) {
  for (size_t i = 0; i < n; ++i)
    y[i] = dropout_keep(seed, step, offset + uint32_t(i), p) ? x[i] / (T(1) - T(p)) : T(0);
}

template <class T>
void dropout_backward(size_t n, const T* dy, uint32_t seed, uint32_t step, float p, T* dx, uint32_t offset = 0) {
  for (size_t i = 0; i < n; ++i)
    dx[i] = dropout_keep(seed, step, offset + uint32_t(i), p) ? dy[i] / (T(1) - T(p)) : T(0);
}

}  // namespace sppnet::net::reference
