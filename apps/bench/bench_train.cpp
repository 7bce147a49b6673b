#include "apps/bench/bench_train.h"

#include "apps/bench/bench_timing.h"
#include "apps/bench/bench_train_shared.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "net/distributed/communicator.h"
#include "net/network.h"

namespace sppnet::apps {
namespace {

// A batch of random encoded views with the given fraction of filled cells.
struct RandomBatch {
  std::vector<float> cells, t, q;
  RandomBatch(uint32_t views, uint32_t grid, double fill, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    const uint32_t rows = views * grid * grid;
    cells.assign(size_t(rows) * net::kEncodedLd, 0.f);
    for (uint32_t r = 0; r < rows; ++r)
      if (u(rng) < fill)
        for (uint32_t c = 0; c < uint32_t(net::kInputChannels); ++c) cells[size_t(r) * net::kEncodedLd + c] = u(rng);
    for (uint32_t v = 0; v < views; ++v) {
      for (int i = 0; i < 3; ++i) t.push_back(4.f * u(rng) - 2.f);
      float qv[4], n = 0;
      for (float& x : qv) {
        x = u(rng) - 0.5f;
        n += x * x;
      }
      for (float x : qv) q.push_back(x / std::sqrt(n));
    }
  }
};

net::NetworkOptions network_options(const BenchTrainOptions& o, uint32_t batch, bool skip_empty_cells) {
  net::NetworkOptions n;
  n.config.grid = o.grid;
  n.config.parameter_multiplier = o.width;
  n.config.bin_pooling = net::parse_bin_pooling(o.bin_pooling);
  n.batch = batch;
  n.skip_empty_cells = skip_empty_cells;
  return n;
}

struct Timed {
  double seconds = 0;  // median per replay
  nlohmann::json layer_ms;
  std::vector<uint32_t> plan;
  float loss = 0;
  double exchange_seconds = 0;  // data-parallel ranks: median per replay of the time in exchanges
  double cpu_seconds = 0;       // mean CPU time of the process per replay (every thread, lavapipe's included)
  size_t cuts = 0;
  size_t dispatches = 0;        // in one step's recordings
};

// Median time of one training step over the random batch (its recording made before the clock starts). Under
// mpirun every rank trains on its share of the batch (data parallel, the step of the whole global batch).
Timed time_training(rt::Context& ctx, const BenchTrainOptions& o, const RandomBatch& batch, bool skip_empty_cells) {
  net::distributed::Communicator& ranks = net::distributed::world();
  const auto share = net::distributed::share_of(uint32_t(o.batch), ranks.rank(), ranks.size());
  if (share.count == 0) throw std::invalid_argument("bench train: a batch of at least one view per rank is needed");
  net::NetworkOptions no = network_options(o, uint32_t(share.count), skip_empty_cells);
  if (ranks.size() > 1) no.ranks = &ranks, no.global_batch = uint32_t(o.batch), no.first_view = uint32_t(share.first);
  net::Network net(ctx, no);
  const size_t row_floats = size_t(o.grid) * o.grid * net::kEncodedLd;
  net.upload_batch(batch.cells.data() + share.first * row_floats, batch.t.data() + share.first * 3,
                   batch.q.data() + share.first * 4);
  rt::RecordingChain& rec = net.recording(net::Network::Pass::TrainStep);
  uint32_t step = 1;
  std::vector<double> exchanges;
  auto run = [&] {
    net.set_step(step++, 1e-3f);
    rec.run();
    exchanges.push_back(net.take_exchange_seconds());
  };
  Timed t;
  run();  // a warm-up step: compilation, first touch of memory
  const double cpu0 = process_cpu_seconds();
  t.seconds = median_seconds(o.steps, run, /*warmup=*/0);
  t.cpu_seconds = (process_cpu_seconds() - cpu0) / o.steps;
  std::sort(exchanges.begin() + 1, exchanges.end());  // the warm-up's first
  t.exchange_seconds = exchanges[1 + (exchanges.size() - 1) / 2];
  t.cuts = rec.cuts();
  t.dispatches = rec.dispatch_count();
  if (ctx.profiling()) t.layer_ms = layer_times(rec);
  t.plan = net.row_plan();
  t.loss = net.download_loss().loss;
  return t;
}

// Median latency of one view: upload, forward pass, download of the pose.
Timed time_inference(rt::Context& ctx, const BenchTrainOptions& o, const RandomBatch& batch, bool skip_empty_cells) {
  net::Network net(ctx, network_options(o, 1, skip_empty_cells));
  net.upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());
  rt::RecordingChain& rec = net.recording(net::Network::Pass::Infer);
  std::vector<float> t, q;
  auto run = [&] {
    net.upload_batch(batch.cells.data(), batch.t.data(), batch.q.data());  // a real query uploads its view
    rec.run();
    net.download_poses(t, q);
  };
  Timed r;
  r.seconds = median_seconds(std::max(20, o.steps), run, /*warmup=*/20);  // the thread pool and caches settle
  if (ctx.profiling()) r.layer_ms = layer_times(rec);
  r.plan = net.row_plan();
  return r;
}

// Per-layer GPU times of the skipping network. Timestamps around every dispatch serialize the dispatches, so the
// timed replays run without them (unless --profile asked for them there too) and the breakdown comes from a
// separate profiled context and network: one replay after a warm-up. Empty where the device has no timestamps.
using TimeFn = Timed (*)(rt::Context&, const BenchTrainOptions&, const RandomBatch&, bool);
nlohmann::json layer_breakdown(const rt::Context& ctx, const Timed& timed, TimeFn time, BenchTrainOptions o,
                               const RandomBatch& batch) {
  if (ctx.profiling()) return timed.layer_ms;
  rt::ContextOptions profiled;
  profiled.profile = true;
  rt::Context pctx(profiled);
  if (!pctx.profiling()) return {};
  o.steps = 1;
  return time(pctx, o, batch, true).layer_ms;
}

uint64_t total_rows(const std::vector<uint32_t>& plan) {
  uint64_t n = 0;
  for (uint32_t r : plan) n += r;
  return n;
}

// Median seconds of one bare all-reduce of the model's gradient (every parameter, float32) between the ranks,
// after a barrier: the transport's own cost, without the waits for a slower rank that a step's exchanges include.
double bare_allreduce_seconds(const BenchTrainOptions& o) {
  net::distributed::Communicator& ranks = net::distributed::world();
  std::vector<float> g(size_t(net::parameter_count(network_options(o, 1, true).config)), 1.f);
  return median_seconds(5, [&] {
    ranks.barrier();
    ranks.allreduce_sum(std::span<float>(g));
  });
}

}  // namespace

int bench_train(const BenchTrainOptions& o) {
  rt::Context ctx;
  RandomBatch batch(o.batch, o.grid, o.fill, 1);
  const Timed skip = time_training(ctx, o, batch, true);
  const double sps = o.batch / skip.seconds;
  // Data-parallel ranks (under mpirun): the throughput of the global batch, reported by rank 0 alone; the
  // comparisons below would only repeat one process's figures.
  net::distributed::Communicator& ranks = net::distributed::world();
  const bool ranked = ranks.size() > 1;
  const double bare_allreduce = ranked ? bare_allreduce_seconds(o) : 0.0;  // every rank takes part
  if (ranks.rank() != 0) return 0;

  nlohmann::json r;
  r["device"] = ctx.info().name;
  r["grid"] = o.grid;
  r["batch"] = o.batch;
  r["fill"] = o.fill;
  r["width"] = o.width;
  r["bin_pooling"] = o.bin_pooling;  // the peer pools by the maximum whatever this says
  r["params"] = net::parameter_count(network_options(o, 1, true).config);
  r["step_ms"] = skip.seconds * 1e3;
  r["step_cpu_ms"] = skip.cpu_seconds * 1e3;
  r["samples_per_s"] = sps;
  r["rows_computed"] = total_rows(skip.plan);
  r["cells"] = uint64_t(o.batch) * o.grid * o.grid;
  r["loss"] = skip.loss;
  r["ranks"] = ranks.size();
  r["allreduce_ms"] = skip.exchange_seconds * 1e3;
  r["cuts"] = skip.cuts;
  r["dispatches_per_step"] = skip.dispatches;
  r["submits_per_step"] = skip.cuts + 1;  // one per recording of the chain
  if (!ranked) add_eigen_reference(r, o, skip.seconds);  // with --fill < 1, of the work a dense step would do
  if (ranked) r["gradient_allreduce_ms"] = bare_allreduce * 1e3;
  if (o.fill < 1.0 && !ranked) {  // the gain of skipping empty cells, measured against computing them in the same run
    const Timed dense = time_training(ctx, o, batch, false);
    r["dense_samples_per_s"] = o.batch / dense.seconds;
    r["skip_speedup"] = dense.seconds / skip.seconds;
  }
  if (nlohmann::json layers = ranked ? nlohmann::json() : layer_breakdown(ctx, skip, time_training, o, batch);
      !layers.empty())
    r["layer_ms"] = layers;
  if (!o.no_peer && !ranked) add_training_peer(r, o, sps);
  if (o.json) {
    std::cout << r.dump(2) << "\n";
    return 0;
  }
  std::printf("device: %s\nSPP-Net grid %d, width %g%s, %lld parameters, batch %d, fill %.2f\n", ctx.info().name.c_str(),
              o.grid, o.width, o.bin_pooling == "mean" ? " (mean bins; the peer's take the maximum)" : "",
              (long long)r["params"].get<int64_t>(), o.batch, o.fill);
  std::printf("sppnet (Vulkan): %.1f ms per step, %.2f samples/s (%llu of %llu cell rows computed)\n",
              skip.seconds * 1e3, sps, (unsigned long long)r["rows_computed"].get<uint64_t>(),
              (unsigned long long)r["cells"].get<uint64_t>());
  std::printf("%zu dispatches in %zu submit(s) per step; %.1f ms of CPU time per step, every thread\n",
              skip.dispatches, skip.cuts + 1, skip.cpu_seconds * 1e3);
  if (r.contains("gflops")) print_eigen_reference(r);
  if (r.contains("skip_speedup"))
    std::printf("every cell computed: %.2f samples/s  →  skipping empty cells is %.2f× faster\n",
                r["dense_samples_per_s"].get<double>(), r["skip_speedup"].get<double>());
  if (r.contains("peer")) print_training_peer(r, "");
  if (r.contains("layer_ms")) print_layer_times(r["layer_ms"], "one separate profiled replay");
  return 0;
}

int bench_infer(const BenchTrainOptions& o) {
  rt::Context ctx;
  RandomBatch batch(1, o.grid, o.fill, 2);
  const Timed skip = time_inference(ctx, o, batch, true);
  const double ms = skip.seconds * 1e3;
  nlohmann::json r{{"device", ctx.info().name}, {"grid", o.grid}, {"fill", o.fill}, {"infer_ms_per_image", ms},
                   {"rows_computed", total_rows(skip.plan)}};
  if (o.fill < 1.0) {
    const Timed dense = time_inference(ctx, o, batch, false);
    r["dense_infer_ms_per_image"] = dense.seconds * 1e3;
    r["skip_speedup"] = dense.seconds / skip.seconds;
  }
  if (nlohmann::json layers = layer_breakdown(ctx, skip, time_inference, o, batch); !layers.empty())
    r["layer_ms"] = layers;
  if (!o.no_peer) {
    nlohmann::json peer = run_peer(o, true);
    r["peer"] = peer;
    if (peer.contains("infer_ms_per_image")) r["ratio"] = peer["infer_ms_per_image"].get<double>() / ms;
  }
  if (o.json) {
    std::cout << r.dump(2) << "\n";
    return 0;
  }
  std::printf("device: %s\nsppnet (Vulkan): %.3f ms per view (grid %d, fill %.2f, upload + forward + download)\n",
              ctx.info().name.c_str(), ms, o.grid, o.fill);
  if (r.contains("skip_speedup"))
    std::printf("every cell computed: %.3f ms  →  skipping empty cells is %.2f× faster\n",
                r["dense_infer_ms_per_image"].get<double>(), r["skip_speedup"].get<double>());
  if (r.contains("peer")) {
    if (r["peer"].contains("error"))
      std::printf("peer: %s\n", r["peer"]["error"].get<std::string>().c_str());
    else
      std::printf("peer (%s): %.3f ms per view  →  speed-up %.2f\n", peer_label(r["peer"]).c_str(),
                  r["peer"]["infer_ms_per_image"].get<double>(), r["ratio"].get<double>());
  }
  if (r.contains("layer_ms")) print_layer_times(r["layer_ms"], "one separate profiled replay");
  return 0;
}

}  // namespace sppnet::apps
