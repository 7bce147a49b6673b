#pragma once
// `sppnet bench train --workspace WS [--synthetic]`: the training loop itself (net::Trainer) on a workspace's real
// and synthetic views, so that a step's host work (views fetched, synthetic ones rebuilt, encoded; the batch
// uploaded) is measured with its device work: the wall-clock step, the batch's preparation beside the device, the
// host work the device waited for, the device's replay, dispatches and submits, the device time by kernel family
// (a separate profiled run), the dense step's GEMM rate against Eigen's and the PyTorch peer, all in one run.
// In the full binary only: reading a workspace needs OpenCV and Embree, which the lean sppnet-bench leaves out; so
// it sits with the verbs, not in apps/bench/ (whose layer may not include apps/workspace/).
#include "apps/bench/bench_train.h"

namespace sppnet::apps {

int bench_train_workspace(const BenchTrainOptions& o);

}  // namespace sppnet::apps
