#pragma once
// The batch-norm moments of a global batch from those of its ranks' shares: BatchNorm::local_moments writes, per
// channel, (W = Σ weights, mean, M2 = Σ w (x − mean)²) as three arrays of `stride` floats; every rank gathers
// every rank's and combines them here, in rank order and in double, so all ranks get the same moments bit for bit.
#include <cstdint>
#include <span>

namespace sppnet::net::distributed {

// gathered: ranks × 3·stride floats, rank-major; out: 3·stride floats (channels past ch are zero). Chan et al.'s
// pairwise update, the combination shaders/batchnorm.comp applies to row chunks.
void combine_moments(std::span<const float> gathered, uint32_t ranks, uint32_t ch, uint32_t stride,
                     std::span<float> out);

}  // namespace sppnet::net::distributed
