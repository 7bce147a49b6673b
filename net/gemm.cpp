#include "net/gemm.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace sppnet::net {
namespace {

struct GemmPush {
  uint32_t m, n, k, lda, ldb, ldc, a_off, b_off, c_off, bias_off, scale_off, shift_off;
};

void require_multiple_of_4(uint32_t v, const char* what) {
  if (v % 4) throw std::invalid_argument(std::string("gemm: ") + what + " = " + std::to_string(v) + " is not a multiple of 4");
}

void require_fits(uint64_t elems, const rt::Buffer& buf, const char* operand) {
  if (elems * sizeof(float) > buf.bytes())
    throw std::invalid_argument(std::string("gemm: operand ") + operand + " needs " + std::to_string(elems) +
                                " floats but buffer '" + buf.name() + "' holds " + std::to_string(buf.bytes() / 4));
}

}  // namespace

std::string GemmTile::str() const {
  return std::to_string(lx) + "x" + std::to_string(ly) + (lane_cols ? "c" + std::to_string(lane_cols) : "") + "/" +
         std::to_string(tm) + "x" + std::to_string(4 * tn4);
}

GemmTile default_gemm_tile(const rt::DeviceInfo& device, GemmOp op, const GemmDims& d) {
  if (!device.is_cpu()) return {16, 16, 4, 1};
  // lavapipe: 16 invocations (two 8-lane subgroups) of 16×16 register tiles won the sweep in BENCHMARKS.md; larger
  // tiles gain little and cost seconds of LLVM compile time per pipeline. Narrow products get narrower tiles.
  auto groups = [&](const GemmTile& t) {
    uint64_t cols = uint64_t(t.cols_per_row()) * 4 * t.tn4, rows = uint64_t(t.ly) * (t.lx / t.cols_per_row()) * t.tm;
    return ((d.n + cols - 1) / cols) * ((d.m + rows - 1) / rows);
  };
  // OP_TN (the weight gradients: a few rows and columns, a reduction over every cell of the batch) keeps its tile
  // tall: on lavapipe each vec4 fetch costs a call and a lane-by-lane gather, so a 16×8 tile (24 fetches per 512
  // FMAs) beats the 4×12 that splitting it into eight workgroups gave (16 per 192), even with only two
  // workgroups for two cores (BENCHMARKS.md).
  const bool tn = op == GemmOp::TN;
  // Eight columns per invocation from 5 columns on (not four): 24 fetches per 512 FMAs instead of 20 per 256.
  GemmTile t{16, 1, 16, std::clamp<uint32_t>((d.n + 63) / 64, d.n > 4 ? 2 : 1, tn ? 2 : 4)};
  // No taller than the product (one view's fc layers are GEMVs: rows past m would be clamped copies, wasted
  // FMAs); OP_TN loads A four rows at a time.
  const uint32_t min_tm = tn ? 4 : 1;
  while (t.tm / 2 >= std::max(d.m, min_tm)) t.tm /= 2;
  // Enough workgroups to keep every core busy: fewer rows first, then fewer columns per invocation.
  const uint64_t min_groups = tn ? 2 : 8;
  while (groups(t) < min_groups && t.tm > 4) t.tm /= 2;
  while (groups(t) < min_groups && t.tn4 > 1) t.tn4 /= 2;
  // Narrow products (the demo's 1×1 convolutions have 8 to 64 output channels): no more invocations side by side
  // on columns than the product has columns for, the others stacked on rows. The vector of 8 consecutive x stays
  // whole: below 8 columns' worth, x splits into lanes on columns and lanes on rows. OP_TN, whose few rows (a
  // weight's) leave little to stack, keeps one row of invocations per workgroup and only fills its vector so.
  while (t.lx > 1 && uint64_t(t.lx / 2) * 4 * t.tn4 >= d.n) {
    t.lx /= 2;
    if (!tn) t.ly *= 2;
  }
  if (t.lx < 8 && (tn || t.ly % (8 / t.lx) == 0)) {
    t.lane_cols = t.lx;
    if (!tn) t.ly /= 8 / t.lx;
    t.lx = 8;
  }
  while (tn && groups(t) < min_groups && t.tm > 4) t.tm /= 2;  // the rows the lanes now stack
  // A product wider than 32 columns that the workgroup's columns do not divide (the grouped first convolutions'
  // 96, the weight gradients' 133 input channels) takes, of a few tiles of the same size, the one that leaves the
  // fewest columns idle; ties keep the tile above. Measured (BENCHMARKS.md): the 96-column product 1.6× faster on
  // 8 invocations of 12 columns, its 133-column weight gradient 1.7× on 4 lanes of 12 columns.
  if (d.n > 32) {
    auto idle = [&](const GemmTile& c) {
      const uint64_t cols = uint64_t(c.cols_per_row()) * 4 * c.tn4;
      return (d.n + cols - 1) / cols * cols - d.n;
    };
    const uint32_t tm = t.tm;
    for (uint32_t tn4 = 2; tn4 <= (tn ? 3u : 4u); ++tn4) {
      // 16 invocations on columns; 8 (stacked twice on rows, as the narrowing above does; OP_TN keeps one row
      // of invocations); OP_TN also 4 lanes on columns and 2 on rows.
      std::vector<GemmTile> candidates{{16, 1, tm, tn4}, {8, tn ? 1u : 2u, tm, tn4}};
      if (tn) candidates.push_back({8, 1, tm, tn4, 4});
      for (const GemmTile& c : candidates)
        if (idle(c) < idle(t)) t = c;
    }
  }
  return t;
}

const rt::Kernel& Gemm::kernel(GemmOp op, GemmEpilogue e, const GemmTile& t, bool whole_vec4) {
  std::string key = std::string(gemm_op_name(op)) + (e.bias ? "b" : "") + (e.accumulate ? "a" : "") +
                    (e.relu ? "r" : "") + (e.affine ? "f" : "") + (whole_vec4 ? "v" : "") + t.str();
  auto& slot = kernels_[key];
  if (!slot) {
    rt::KernelDesc desc;
    desc.shader = op == GemmOp::NN ? "gemm_nn" : op == GemmOp::NT ? "gemm_nt" : "gemm_tn";
    desc.buffers = 5;
    desc.texel_bindings = 0b0011;  // A, B
    desc.push_bytes = sizeof(GemmPush);
    desc.spec = {{0, t.lx}, {1, t.ly}, {2, t.tm}, {3, t.tn4}, {4, e.bias}, {5, e.accumulate}, {6, e.relu}, {8, e.affine},
                 {9, whole_vec4}, {10, t.lane_cols}};
    slot = std::make_unique<rt::Kernel>(ctx_, desc);
  }
  return *slot;
}

void Gemm::record(rt::Recording& rec, GemmOp op, const GemmDims& dims, const rt::Buffer& a, const rt::Buffer& b,
                  const rt::Buffer& c, const rt::Buffer* bias, GemmEpilogue epilogue, std::string label,
                  const rt::Buffer* affine) {
  GemmDims d = dims.resolved(op, 4);
  record(rec, op, d, a, b, c, bias, epilogue, default_gemm_tile(ctx_.info(), op, d), std::move(label), affine);
}

void Gemm::record(rt::Recording& rec, GemmOp op, const GemmDims& dims, const rt::Buffer& a, const rt::Buffer& b,
                  const rt::Buffer& c, const rt::Buffer* bias, GemmEpilogue epilogue, const GemmTile& tile,
                  std::string label, const rt::Buffer* affine) {
  GemmDims d = dims.resolved(op, 4);
  if (d.m == 0 || d.n == 0 || d.k == 0) throw std::invalid_argument("gemm: empty product");
  require_multiple_of_4(d.lda, "lda");
  require_multiple_of_4(d.ldb, "ldb");
  require_multiple_of_4(d.a_off, "a offset");
  require_multiple_of_4(d.b_off, "b offset");
  if (d.lda < (op == GemmOp::TN ? d.m : d.k) || d.ldb < (op == GemmOp::NT ? d.k : d.n) || d.ldc < d.n)
    throw std::invalid_argument("gemm: a leading dimension is smaller than its row");
  if (op == GemmOp::TN && tile.tm % 4) throw std::invalid_argument("gemm: TN needs a row tile that is a multiple of 4");
  require_fits(d.a_extent(op), a, "A");
  require_fits(d.b_extent(op), b, "B");
  require_fits(d.c_extent(), c, "C");
  if (epilogue.bias != (bias != nullptr)) throw std::invalid_argument("gemm: bias buffer given iff epilogue.bias");
  if (bias) require_fits(uint64_t(d.bias_off) + d.n, *bias, "bias");
  if (epilogue.affine != (affine != nullptr)) throw std::invalid_argument("gemm: affine buffer given iff epilogue.affine");
  if (affine) require_fits(uint64_t(std::max(d.scale_off, d.shift_off)) + d.n, *affine, "affine");

  GemmPush push{d.m, d.n, d.k, d.lda, d.ldb, d.ldc, d.a_off, d.b_off, d.c_off, d.bias_off, d.scale_off, d.shift_off};
  if (tile.lane_cols && tile.lx % tile.lane_cols)
    throw std::invalid_argument("gemm: tile " + tile.str() + ": lanes on columns must divide the workgroup's x");
  uint32_t cols = tile.cols_per_row() * 4 * tile.tn4, rows = tile.ly * (tile.lx / tile.cols_per_row()) * tile.tm;
  std::array<uint32_t, 3> groups{(d.n + cols - 1) / cols, (d.m + rows - 1) / rows, 1};
  // Bindings must exist even when unused: A stands in (read by nothing).
  const bool whole_vec4 = d.n % 4 == 0 && d.ldc % 4 == 0 && d.c_off % 4 == 0;
  rec.dispatch(kernel(op, epilogue, tile, whole_vec4), {&a, &b, &c, bias ? bias : &a, affine ? affine : &a}, push, groups,
               label.empty() ? std::string("gemm_") + gemm_op_name(op) : std::move(label));
}

}  // namespace sppnet::net
