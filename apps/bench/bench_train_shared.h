#pragma once
// What `bench train` on random batches (apps/bench/bench_train.cpp) and on a workspace's views
// (apps/bench_train_workspace.cpp) share: the PyTorch peer at the same size, the device time of a profiled
// step by kernel family, the process's CPU time.
#include <string>

#include <nlohmann/json.hpp>

#include "apps/bench/bench_train.h"
#include "runtime/recording_chain.h"

namespace sppnet::apps {

// Runs the project's PyTorch reference (--peer PATH, else $SPPNET_TORCH_REFERENCE, else scripts/torch_reference.py)
// at the options' size; returns its JSON line, or a JSON object with "error". For inference alone its training
// part runs at a tiny batch, one step (its latency figure does not depend on them).
nlohmann::json run_peer(BenchTrainOptions o, bool infer_only);

// The dense step's GEMMs at Eigen's rate on this CPU, measured now (the physical reference of a step's time), into
// `r`: gemm_flops_per_step, gflops (of a step of `step_seconds`), eigen_gflops, eigen_floor_ms, step_over_eigen_floor.
// Counted dense (every cell): a step that skips empty cells does less, so its rate is of the dense step it stands
// in for.
void add_eigen_reference(nlohmann::json& r, const BenchTrainOptions& o, double step_seconds);
void print_eigen_reference(const nlohmann::json& r);  // one line, of add_eigen_reference's fields

// The PyTorch peer's training step at the options' size, into `r`: peer, and where it ran, peer_samples_per_s and
// ratio (`samples_per_s` over the peer's).
void add_training_peer(nlohmann::json& r, const BenchTrainOptions& o, double samples_per_s);
// One line, of add_training_peer's fields; `what` says what the peer trained on (after its thread count).
void print_training_peer(const nlohmann::json& r, const char* what);
// What and where the peer ran, from its JSON: "PyTorch CPU, N threads" or "PyTorch CUDA, GPU".
std::string peer_label(const nlohmann::json& peer);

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
