#pragma once
// `sppnet bench gemm|train|infer`: benchmarks of the engine, each measuring its reference in the same run (Eigen,
// the PyTorch peer); the measuring code is in apps/bench/. `bench synth` is added by apps/bench/bench_synth.h.
#include <CLI/CLI.hpp>

namespace sppnet::apps {

void add_bench_commands(CLI::App& app);

}  // namespace sppnet::apps
