#pragma once
// CPU twin of shaders/adam.comp: one torch.optim.Adam step with L2 weight decay (weight_decay
// added to the gradient, not decoupled as in AdamW). Defaults are the SPP-Net training settings of the peer.
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace sppnet::net::reference {

struct AdamParams {
  float lr = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, eps = 1e-8f, weight_decay = 1e-5f;
};

// Updates w, m (first moment) and v (second moment) in place; `step` counts from 1 (the bias corrections divide by
// zero at 0). w -= lr · m̂ / (sqrt(v̂) + eps) with m̂ = m/(1 − β1^t), v̂ = v/(1 − β2^t), g' = g + wd·w.
template <class T>
void adam_step(size_t n, T* w, const T* g, T* m, T* v, const AdamParams& p, uint32_t step) {
  const T b1 = T(p.beta1), b2 = T(p.beta2), lr = T(p.lr), eps = T(p.eps), wd = T(p.weight_decay);
  // The corrections in double: β2^t is 1 − O(1e-3) at small t, where T = float would lose digits.
  const T c1 = T(1.0 - std::pow(double(p.beta1), double(step)));
  const T c2 = T(1.0 - std::pow(double(p.beta2), double(step)));
  for (size_t i = 0; i < n; ++i) {
    const T gi = g[i] + wd * w[i];
    m[i] = b1 * m[i] + (T(1) - b1) * gi;
    v[i] = b2 * v[i] + (T(1) - b2) * gi * gi;
    w[i] -= lr * (m[i] / c1) / (std::sqrt(v[i] / c2) + eps);
  }
}

}  // namespace sppnet::net::reference
