#pragma once
// `sppnet bench train --ranks N`: data-parallel training throughput against one process, in the same run. It
// starts `mpirun -np N` of this binary's `bench train` with one lavapipe thread per rank (LP_NUM_THREADS=1), then
// one process of it with N threads (LP_NUM_THREADS=N), each on the same random global batch, and reports both
// (`--json`: samples_per_s, one_process_samples_per_s, ratio, allreduce_ms and both runs' documents).
#include "apps/bench/bench_train.h"

namespace sppnet::apps {

int bench_train_ranks(const BenchTrainOptions& o, int ranks);

}  // namespace sppnet::apps
