#pragma once
// `sppnet bench gemm`: every GEMM of an SPP-Net training step, Vulkan kernel vs its Eigen twin in the same run.
#include <cstdint>
#include <optional>
#include <string>

namespace sppnet::apps {

struct BenchGemmOptions {
  bool json = false;
  int grid = 16;
  int batch = 300;
  double width = 1.0;               // the paper's width (parameter multiplier) of the network's layers
  int reps = 5;                     // timed runs per side (median reported), after one warm-up
  std::optional<uint32_t> device;
  std::string tile;                 // "LXxLY/TMxTN" to override the device's default tile
  std::string only;                 // run only layers whose name contains this
};

int bench_gemm(const BenchGemmOptions& options);

// Every GEMM of one dense training step at this size (net/spp_shapes.h, repeats counted): their FLOPs, and the time
// Eigen takes for them on this CPU, measured now (median of `reps` per shape, with Eigen's threads or one thread,
// whichever is faster). The reference against which a step's GEMM rate is reported by `bench train`: the floor of
// a step at Eigen's rate.
struct StepGemmReference {
  double flops = 0;
  double eigen_seconds = 0;
};
StepGemmReference eigen_step_gemms(int grid, int batch, double width, int reps);

}  // namespace sppnet::apps
