#pragma once
// Records matrix products (shaders/gemm.comp) on a Recording, choosing the register tile per device and keeping
// one pipeline per (layout, epilogue, tile) so a model's dozens of GEMMs share a handful of pipelines.
#include <map>
#include <memory>
#include <string>

#include "net/gemm_types.h"
#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct GemmTile {
  uint32_t lx = 8, ly = 1;  // workgroup size
  uint32_t tm = 4, tn4 = 2; // register tile per invocation: tm rows × 4·tn4 columns
  // 0: the lx invocations along x sit side by side on columns. Otherwise a divisor of lx: that many side by side
  // on columns, the rest of x stacked on rows (lavapipe runs 8 consecutive x as one vector: a product narrower
  // than 8 invocations' columns keeps every lane busy so).
  uint32_t lane_cols = 0;
  uint32_t cols_per_row() const { return lane_cols ? lane_cols : lx; }  // invocations side by side on columns
  std::string str() const;  // "LXxLY/TMxTN", or "LXxLYcC/TMxTN" with lane_cols C
};

// The tile a device of this kind runs best (measured: BENCHMARKS.md).
GemmTile default_gemm_tile(const rt::DeviceInfo& device, GemmOp op, const GemmDims& dims);

class Gemm {
 public:
  explicit Gemm(rt::Context& ctx) : ctx_(ctx) {}

  // C = op(A)·op(B) [+bias] [+C] [ReLU]. Leading dimensions and offsets must be multiples of 4 (dims with zero
  // leading dimensions get the tight value rounded up to 4); the padding they leave may hold anything, Inf and NaN
  // included, and never reaches C. `bias` is required iff epilogue.bias.
  void record(rt::Recording& rec, GemmOp op, const GemmDims& dims, const rt::Buffer& a, const rt::Buffer& b,
              const rt::Buffer& c, const rt::Buffer* bias = nullptr, GemmEpilogue epilogue = {},
              std::string label = {}, const rt::Buffer* affine = nullptr);
  // Same with an explicit tile (benchmarks and tile sweeps).
  void record(rt::Recording& rec, GemmOp op, const GemmDims& dims, const rt::Buffer& a, const rt::Buffer& b,
              const rt::Buffer& c, const rt::Buffer* bias, GemmEpilogue epilogue, const GemmTile& tile,
              std::string label = {}, const rt::Buffer* affine = nullptr);

 private:
  const rt::Kernel& kernel(GemmOp op, GemmEpilogue e, const GemmTile& tile, bool whole_vec4);
  rt::Context& ctx_;
  std::map<std::string, std::unique_ptr<rt::Kernel>> kernels_;
};

}  // namespace sppnet::net
