#pragma once
// What `bench train` on random batches (apps/bench/bench_train.cpp) and on a workspace's views
// (apps/bench_train_workspace.cpp) share: the PyTorch peer at the same size, the device time of a profiled
// step by kernel family, the process's CPU time.
#include <nlohmann/json.hpp>

#include "apps/bench/bench_train.h"
#include "runtime/recording_chain.h"

namespace sppnet::apps {

// Runs the project's PyTorch reference (--peer PATH, else $SPPNET_TORCH_REFERENCE, else scripts/torch_reference.py)
// at the options' size; returns its JSON line, or a JSON object with "error". For inference alone its training
// part runs at a tiny batch, one step (its latency figure does not depend on them).
nlohmann::json run_peer(BenchTrainOptions o, bool infer_only);

// Milliseconds of device time in the recording's last profiled replay, per kernel family (a dispatch label's first
// word). Empty unless the context profiles.
nlohmann::json layer_times(const rt::RecordingChain& rec);
// Adds b's milliseconds to a's, family by family.
void add_layer_times(nlohmann::json& a, const nlohmann::json& b);
// `what` says which replays the times are of.
void print_layer_times(const nlohmann::json& j, const char* what);

// CPU time of this process so far, every thread. On lavapipe the device is this process's threads, so a step's
// CPU time is its work, stretched only by what shares the cores' execution units: on the shared 2-vCPU machine of
// BENCHMARKS.md ~1.2× between a quiet and a busy machine, where the wall-clock step stretched up to 2×.
double process_cpu_seconds();

}  // namespace sppnet::apps
