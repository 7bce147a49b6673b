#pragma once
// `sppnet bench train` and `sppnet bench infer`: SPP-Net training throughput and single-view latency on the
// device, with the PyTorch reference (scripts/torch_reference.py) measured in the same run for the ratio.
#include <cstdint>
#include <string>

namespace sppnet::apps {

struct BenchTrainOptions {
  bool json = false;
  int grid = 16;
  int batch = 300;
  double fill = 1.0;     // fraction of grid cells holding a feature (real views: 0.4–0.7)
  double width = 1.0;
  std::string bin_pooling = "max";  // each pyramid bin's max or mean over its cells (train --bin-pooling)
  int steps = 5;         // timed steps (median), after one warm-up
  std::string peer;      // path of torch_reference.py; empty: $SPPNET_TORCH_REFERENCE, then scripts/
  bool no_peer = false;
  std::string peer_device = "cpu";  // where the peer runs: "cpu" (its threads: this machine's) or "cuda"
  // The full sppnet binary only: the real training loop on a workspace's views (apps/bench_train_workspace.h).
  std::string workspace;  // empty: random batches
  bool synthetic = false;  // the workspace's synthetic views join its real ones
};

int bench_train(const BenchTrainOptions& o);
int bench_infer(const BenchTrainOptions& o);

}  // namespace sppnet::apps
