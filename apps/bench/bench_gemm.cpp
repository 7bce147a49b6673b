#include "apps/bench/bench_gemm.h"

#include "apps/bench/bench_timing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <vector>

#include "net/gemm.h"
#include "net/reference/gemm.h"
#include "net/spp_shapes.h"

namespace sppnet::apps {
namespace {

std::vector<float> random_floats(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

net::GemmTile parse_tile(const std::string& s) {
  net::GemmTile t;
  unsigned tn = 0;
  char extra = 0;
  const bool split = s.find('c') != std::string::npos;  // LXxLYcC/TMxTN: C of the LX invocations on columns
  const int fields = split ? std::sscanf(s.c_str(), "%ux%uc%u/%ux%u%c", &t.lx, &t.ly, &t.lane_cols, &t.tm, &tn, &extra)
                           : std::sscanf(s.c_str(), "%ux%u/%ux%u%c", &t.lx, &t.ly, &t.tm, &tn, &extra);
  if (fields != (split ? 5 : 4) || tn % 4 || !tn || !t.tm || !t.lx || !t.ly || (split && (!t.lane_cols || t.lx % t.lane_cols)))
    throw std::invalid_argument("--tile '" + s + "': expected LXxLY/TMxTN or LXxLYcC/TMxTN with TN a multiple of 4 and C "
                                "dividing LX, e.g. 16x1/16x16 or 8x2c4/16x8");
  t.tn4 = tn / 4;
  return t;
}

// One product split into pieces whose operands each fit the device's maxStorageBufferRange: pieces of rows for
// NN/NT, pieces of the reduction (accumulated into one C) for TN. Each piece has its own buffers.
class DeviceProduct {
 public:
  DeviceProduct(rt::Context& ctx, net::Gemm& gemm, const net::SppGemm& g, const std::vector<float>& a,
                const std::vector<float>& b, const std::optional<net::GemmTile>& tile)
      : rec_(ctx) {
    const net::GemmDims& d = g.dims;
    const uint64_t limit = ctx.info().max_storage_buffer_range / sizeof(float);
    const bool split_k = g.op == net::GemmOp::TN;
    const uint64_t per_row = split_k ? std::max(d.lda, d.ldb) : std::max(d.lda, d.ldc);
    uint32_t total = split_k ? d.k : d.m;
    uint32_t step = uint32_t(std::min<uint64_t>(total, limit / per_row));
    if (step == 0) throw std::length_error(g.layer + ": one row exceeds maxStorageBufferRange");
    if (split_k) c_.push_back(std::make_unique<rt::Buffer>(ctx, d.c_extent() * 4, "C"));
    for (uint32_t first = 0; first < total; first += step) {
      net::GemmDims p = d;
      uint32_t len = std::min(step, total - first);
      if (split_k) p.k = len; else p.m = len;
      auto A = std::make_unique<rt::Buffer>(ctx, p.a_extent(g.op) * 4, "A");
      auto B = std::make_unique<rt::Buffer>(ctx, p.b_extent(g.op) * 4, "B");
      // Row-major pieces: rows [first, first+len) of A (NN/NT) or of A and B (TN) are contiguous.
      A->upload(a.data() + uint64_t(first) * d.lda, p.a_extent(g.op) * 4);
      if (split_k) B->upload(b.data() + uint64_t(first) * d.ldb, p.b_extent(g.op) * 4);
      else B->upload(b.data(), p.b_extent(g.op) * 4);
      if (!split_k) c_.push_back(std::make_unique<rt::Buffer>(ctx, p.c_extent() * 4, "C"));
      net::GemmEpilogue e;
      e.accumulate = split_k && first > 0;
      if (e.accumulate) rec_.barrier();
      net::GemmTile t = tile ? *tile : net::default_gemm_tile(ctx.info(), g.op, p);
      gemm.record(rec_, g.op, p, *A, *B, *c_.back(), nullptr, e, t);
      pieces_.push_back({first, len});
      inputs_.push_back(std::move(A));
      inputs_.push_back(std::move(B));
    }
    rec_.finish();
  }
  void run() { rec_.run(); }
  // Gathers C back into one row-major m×ldc array.
  std::vector<float> result(const net::SppGemm& g) const {
    std::vector<float> c(g.dims.c_extent());
    if (g.op == net::GemmOp::TN) {
      c_[0]->download(c.data(), c.size() * 4);
    } else {
      for (size_t i = 0; i < pieces_.size(); ++i)
        c_[i]->download(c.data() + uint64_t(pieces_[i].first) * g.dims.ldc, uint64_t(pieces_[i].len) * g.dims.ldc * 4);
    }
    return c;
  }
  size_t dispatches() const { return pieces_.size(); }
  // GPU time of the last run from timestamps (profiling only), summed over the pieces.
  double gpu_ms() const {
    double ms = 0;
    for (const rt::Timing& t : rec_.timings()) ms += t.ms;
    return ms;
  }

 private:
  struct Piece { uint32_t first, len; };
  rt::Recording rec_;
  std::vector<std::unique_ptr<rt::Buffer>> inputs_, c_;
  std::vector<Piece> pieces_;
};

// Eigen's time for one product: the median over `reps`, with Eigen's threads and with one thread, whichever is
// less. On a machine shared with other work, Eigen's threads wait at every synchronisation for a thread the
// scheduler has parked, and a product with a long reduction (the weight gradients) can then run hundreds of times
// slower than on one thread; the reference is the rate Eigen reaches on this CPU, not that stall.
template <class F>
double eigen_seconds(int reps, F&& product) {
  const int threads = Eigen::nbThreads();
  double s = median_seconds(reps, product);
  if (threads > 1) {
    Eigen::setNbThreads(1);
    s = std::min(s, median_seconds(reps, product));
    Eigen::setNbThreads(threads);
  }
  return s;
}

}  // namespace

StepGemmReference eigen_step_gemms(int grid, int batch, double width, int reps) {
  StepGemmReference r;
  uint32_t seed = 1;
  for (const net::SppGemm& g : net::spp_training_gemms(grid, batch, width)) {
    const net::GemmDims& d = g.dims;
    const std::vector<float> a = random_floats(d.a_extent(g.op), seed++), b = random_floats(d.b_extent(g.op), seed++);
    std::vector<float> c(d.c_extent());
    const double s = eigen_seconds(reps, [&] { net::reference::gemm<float>(g.op, d, a.data(), b.data(), c.data(), nullptr, {}); });
    r.flops += d.flops() * g.count;
    r.eigen_seconds += s * g.count;
  }
  return r;
}

int bench_gemm(const BenchGemmOptions& o) {
  rt::ContextOptions co;
  co.device = o.device;
  rt::Context ctx(co);
  net::Gemm gemm(ctx);
  std::optional<net::GemmTile> tile;
  if (!o.tile.empty()) tile = parse_tile(o.tile);

  nlohmann::json report;
  report["device"] = ctx.info().name;
  report["driver"] = ctx.info().driver;
  report["grid"] = o.grid;
  report["batch"] = o.batch;
  report["width"] = o.width;
  report["eigen_threads"] = Eigen::nbThreads();
  if (!o.json)
    std::printf("device: %s (%s)\nEigen threads: %d (or one, where faster), grid %d, width %g, batch %d, median of %d\n\n%-22s %3s %6s %5s %6s %9s %9s %7s %9s\n",
                ctx.info().name.c_str(), ctx.info().driver.c_str(), Eigen::nbThreads(), o.grid, o.width, o.batch, o.reps,
                "layer", "op", "m", "n", "k", "vk GF/s", "eigen GF/s", "ratio", "rel.err");

  double vk_time = 0, eigen_time = 0, flops = 0;
  nlohmann::json shapes = nlohmann::json::array();
  uint32_t seed = 1;
  for (const net::SppGemm& g : net::spp_training_gemms(o.grid, o.batch, o.width)) {
    if (!o.only.empty() && g.layer.find(o.only) == std::string::npos) continue;
    const net::GemmDims& d = g.dims;
    std::vector<float> a = random_floats(d.a_extent(g.op), seed++), b = random_floats(d.b_extent(g.op), seed++);
    std::vector<float> c(d.c_extent());

    DeviceProduct dev(ctx, gemm, g, a, b, tile);
    double vk_s = median_seconds(o.reps, [&] { dev.run(); });
    double eigen_s = eigen_seconds(o.reps, [&] {
      net::reference::gemm<float>(g.op, d, a.data(), b.data(), c.data(), nullptr, {});
    });
    double err = net::gemm_relative_error(dev.result(g).data(), c.data(), d);
    double f = d.flops();
    double vk_gf = f / vk_s * 1e-9, eigen_gf = f / eigen_s * 1e-9;
    vk_time += vk_s * g.count;
    eigen_time += eigen_s * g.count;
    flops += f * g.count;
    nlohmann::json row = {{"layer", g.layer}, {"op", net::gemm_op_name(g.op)}, {"m", d.m}, {"n", d.n},
                          {"k", d.k}, {"count", g.count}, {"vk_gflops", vk_gf}, {"eigen_gflops", eigen_gf},
                          {"ratio", vk_gf / eigen_gf}, {"max_rel_err", err}};
    if (ctx.profiling()) row["gpu_ms"] = dev.gpu_ms();
    shapes.push_back(row);
    if (!o.json) {
      std::printf("%-22s %3s %6u %5u %6u %9.2f %9.2f %7.3f %9.1e", g.layer.c_str(), net::gemm_op_name(g.op), d.m,
                  d.n, d.k, vk_gf, eigen_gf, vk_gf / eigen_gf, err);
      if (ctx.profiling()) std::printf("  gpu %.3f ms in %zu dispatch(es)", dev.gpu_ms(), dev.dispatches());
      std::printf("\n");
    }
  }
  // FLOP-weighted over a training step: total flops over total time, each side.
  double weighted = vk_time > 0 ? eigen_time / vk_time : 0;
  report["shapes"] = shapes;
  report["weighted_ratio"] = weighted;
  report["vk_gflops_total"] = flops / vk_time * 1e-9;
  report["eigen_gflops_total"] = flops / eigen_time * 1e-9;
  if (o.json)
    std::cout << report.dump(2) << "\n";
  else
    std::printf("\nFLOP-weighted over one training step: vulkan %.2f GFLOP/s, eigen %.2f GFLOP/s, ratio %.3f\n",
                flops / vk_time * 1e-9, flops / eigen_time * 1e-9, weighted);
  return 0;
}

}  // namespace sppnet::apps
