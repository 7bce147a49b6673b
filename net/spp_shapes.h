#pragma once
// The matrix products of one SPP-Net training step (paper Table 1), for benchmarks: every layer's forward,
// backward-data and backward-weights GEMM with the multiplicity it has in the network; the branches' first
// convolutions as the one product the network runs ("conv*/1").
#include <string>
#include <vector>

#include "net/gemm_types.h"

namespace sppnet::net {

struct SppGemm {
  std::string layer;   // e.g. "conv0/4 fwd"
  GemmOp op;
  GemmDims dims;       // tight leading dimensions rounded up to 4
  int count = 1;       // how often this exact product occurs in one step
};

// Layers at `grid` × `grid`, `batch` views, `parameter_multiplier` (the paper's width; 1 = its network; ModelConfig).
std::vector<SppGemm> spp_training_gemms(int grid, int batch, double parameter_multiplier = 1.0);

}  // namespace sppnet::net
