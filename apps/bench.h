#pragma once
// `sppnet bench gemm|train|infer`: benchmarks of the engine, each measuring its reference in the same run (Eigen,
// the PyTorch peer); the measuring code is in apps/bench/. `bench synth` is added by apps/bench/bench_synth.h.
#include <CLI/CLI.hpp>

#include "apps/bench/bench_train.h"

namespace sppnet::apps {

// The full sppnet binary passes bench_train_workspace (apps/bench_train_workspace.h): `bench train` then
// takes --workspace WS and --synthetic. The lean sppnet-bench, which reads no workspace, passes nothing.
using BenchTrainFromWorkspace = int (*)(const BenchTrainOptions&);
void add_bench_commands(CLI::App& app, BenchTrainFromWorkspace train_from_workspace = nullptr);

}  // namespace sppnet::apps
