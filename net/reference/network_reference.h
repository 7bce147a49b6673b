#pragma once
// The whole SPP-Net in double precision, composed from the kernels' CPU twins (gemm, relu, batchnorm, spp_pool,
// dropout, pose_loss): one training forward pass — batch statistics, the dropout masks the device draws, Kendall's
// loss — and the gradient of every parameter. It computes every cell (no empty-cell skipping) in one part (no
// batch split), the plainest form of what Network computes, so that Network can be compared with it as a whole.
#include <cstdint>
#include <span>
#include <vector>

#include "net/hash.h"
#include "net/model_config.h"
#include "net/parameters.h"
#include "net/reference/pose_loss.h"

namespace sppnet::net::reference {

struct NetworkReferenceSettings {
  ModelConfig config;
  uint32_t batch = 1;
  uint64_t seed = 1;     // NetworkOptions::seed: it seeds the dropout masks
  uint32_t step = 1;     // StepState::step of the replay: the masks' counter
  float dropout = 0.5f;  // 0: no dropout
  PoseNorm norm = PoseNorm::L2;
};

struct NetworkReferenceResult {
  double loss = 0, t_term = 0, q_term = 0;
  // Every parameter's gradient at its ParameterLayout offset (padding 0); empty unless gradients were asked for.
  std::vector<double> gradients;
  std::vector<double> t, q;  // the pose heads' outputs, batch × 3 and batch × 4
};

// The batch as Network::upload_batch takes it: `cells` batch·G·G rows × kEncodedLd (view-major, grid encoder
// layout), t_gt batch × 3, q_gt batch × 4 (unit). `params` has ParameterLayout(settings.config).floats values.
// Throws std::invalid_argument when the sizes disagree.
NetworkReferenceResult network_reference(const NetworkReferenceSettings& settings, std::span<const double> params,
                                         std::span<const float> cells, std::span<const float> t_gt,
                                         std::span<const float> q_gt, bool gradients = true);

// The dropout seed of fc layer 6 or 7 is the engine's own (net/hash.h), so that the reference draws the same masks.
using net::dropout_layer_seed;

}  // namespace sppnet::net::reference
