#include "net/distributed/batch_moments.h"

#include <algorithm>
#include <stdexcept>

namespace sppnet::net::distributed {

void combine_moments(std::span<const float> gathered, uint32_t ranks, uint32_t ch, uint32_t stride,
                     std::span<float> out) {
  const std::size_t block = 3 * std::size_t(stride);
  if (ch > stride || gathered.size() != ranks * block || out.size() != block)
    throw std::invalid_argument("combine_moments: expected ranks × 3·stride floats in and 3·stride out");
  std::fill(out.begin(), out.end(), 0.f);
  for (uint32_t c = 0; c < ch; ++c) {
    double n = 0, m = 0, m2 = 0;
    for (uint32_t r = 0; r < ranks; ++r) {
      const float* own = gathered.data() + r * block;
      const double nb = own[c], mb = own[stride + c], m2b = own[2 * stride + c];
      if (nb == 0) continue;
      const double nab = n + nb, delta = mb - m;
      m += delta * (nb / nab);
      m2 += m2b + delta * delta * (n * nb / nab);
      n = nab;
    }
    out[c] = float(n), out[stride + c] = float(m), out[2 * stride + c] = float(m2);
  }
}

}  // namespace sppnet::net::distributed
