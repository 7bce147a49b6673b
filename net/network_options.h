#pragma once
// What a Network is built with (read by its buffers, its recorder and its host side alike) and what a replay of
// one of its recordings computes.
#include <cstdint>

#include "net/adam.h"
#include "net/model_config.h"
#include "net/pose_loss.h"

namespace sppnet::net {

namespace distributed {
class Communicator;
}

struct NetworkOptions {
  ModelConfig config;
  uint32_t batch = 300;
  uint64_t seed = 1;           // parameter initialisation and dropout masks
  float dropout = 0.5f;
  LossNorm norm = LossNorm::L2;
  AdamSettings adam;
  uint32_t max_part_views = 0;  // 0: as many views per part as fit a buffer (tests force small parts)
  bool skip_empty_cells = true;  // false: compute every cell (the reference the skipping is tested against)
  // Inference: each per-cell batch norm folded into its layer's GEMM epilogue as a per-channel scale and shift
  // (false: separate batch-norm passes, the reference the fusion is tested against).
  bool fuse_inference_batchnorm = true;
  // Data-parallel training (net/distributed/): this network holds views [first_view, first_view + batch) of a
  // global batch of global_batch views, the others being on the other ranks of `ranks`. Batch-norm statistics,
  // dropout masks, the loss and every gradient are then the global batch's: the training passes are cut where
  // the ranks exchange sums (net/network_recorder.h). Null or a single rank: a network of its own, no cuts.
  distributed::Communicator* ranks = nullptr;
  uint32_t global_batch = 0;  // 0: batch
  uint32_t first_view = 0;
};

// What a replay computes (Network::Pass).
enum class NetworkPass {
  TrainLoss,       // forward with batch statistics, dropout and the loss
  TrainGradients,  // TrainLoss, then the backward pass: every gradient
  TrainStep,       // TrainGradients, then Adam on every parameter
  Infer,           // forward with the running statistics: the poses
  // Infer, then per input cell how many max-pool units (over every level and channel) it wins — the paper's
  // per-feature contribution (§5, "Visualizing leveraged image features"): Network::download_contributions()
  InferWithContributions,
};

}  // namespace sppnet::net
