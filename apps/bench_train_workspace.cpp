#include "apps/bench_train_workspace.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

#include "apps/bench/bench_train_shared.h"
#include "apps/workspace/synthetic_views.h"
#include "net/pose_frame.h"
#include "net/trainer.h"
#include "net/view_source.h"
#include "runtime/context.h"
#include "synth/core/clock.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {
namespace {

// The workspace's training views as the train verb reads them: the real ones, then the synthetic ones if asked.
struct WorkspaceViews {
  synth::Workspace ws;
  std::unique_ptr<net::InMemoryViews> real;
  std::unique_ptr<net::ViewSource> synthetic;
  std::unique_ptr<net::ConcatenatedViews> both;
  const net::ViewSource* all = nullptr;

  WorkspaceViews(const std::string& dir, bool with_synthetic) : ws(synth::read_workspace(dir)) {
    real = std::make_unique<net::InMemoryViews>(ws.map.views);
    if (ws.map.views.empty()) throw std::invalid_argument(dir + ": expected training views, found none");
    all = real.get();
    if (with_synthetic) {
      synthetic = open_synthetic_views(dir, ws);
      both = std::make_unique<net::ConcatenatedViews>(*real, *synthetic);
      all = both.get();
    }
  }
};

// The demo's training settings at the benchmark's size (what is timed does not depend on the learning rate).
net::TrainOptions train_options(const BenchTrainOptions& o, const WorkspaceViews& v, uint64_t steps) {
  net::TrainOptions t;
  t.config.grid = o.grid;
  t.config.parameter_multiplier = o.width;
  t.config.bin_pooling = net::parse_bin_pooling(o.bin_pooling);
  t.batch = uint32_t(o.batch);
  t.epochs = 0;
  t.max_steps = steps;
  t.lr = 1e-3f;
  t.dropout = 0;
  t.seed = 1;
  t.frame = net::fit_pose_frame(*v.real);
  return t;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return x.empty() ? 0 : x[x.size() / 2];
}

}  // namespace

int bench_train_workspace(const BenchTrainOptions& o) {
  std::unique_ptr<const WorkspaceViews> opened;
  try {
    opened = std::make_unique<const WorkspaceViews>(o.workspace, o.synthetic);
  } catch (const synth::FormatError& e) {  // a missing, damaged or mismatched file: bad input, named by it
    throw std::invalid_argument(e.what());
  }
  const WorkspaceViews& views = *opened;
  if (views.all->size() < size_t(o.batch))
    throw std::invalid_argument(o.workspace + ": expected at least one batch of " + std::to_string(o.batch) +
                                " training views, found " + std::to_string(views.all->size()));
  rt::Context ctx;
  // The timed run: one warm-up step (pipelines compiled, memory first touched), then o.steps steps.
  net::Trainer trainer(ctx, train_options(o, views, uint64_t(o.steps) + 1), *views.all);
  std::vector<double> wall, prepare, host, device;
  synth::Clock::time_point last = synth::Clock::now();
  double cpu0 = 0;
  size_t dispatches = 0, cuts = 0;
  uint64_t rows = 0;
  net::Trainer::Callbacks cb;
  cb.on_step = [&](uint32_t step, const net::LossValues&) {
    const synth::Clock::time_point now = synth::Clock::now();
    if (step == 1) {
      cpu0 = process_cpu_seconds();
    } else {
      const net::Trainer::StepSeconds s = trainer.last_step_seconds();
      wall.push_back(std::chrono::duration<double>(now - last).count());
      prepare.push_back(s.prepare), host.push_back(s.host), device.push_back(s.device);
      rt::RecordingChain& rec = trainer.network().recording(net::Network::Pass::TrainStep);
      dispatches += rec.dispatch_count(), cuts += rec.cuts();
      for (uint32_t r : trainer.network().row_plan()) rows += r;
    }
    last = now;
  };
  trainer.run(cb);
  const double cpu = (process_cpu_seconds() - cpu0) / o.steps;
  const double step = median(wall);

  nlohmann::json r;
  r["device"] = ctx.info().name;
  r["workspace"] = o.workspace;
  r["real_views"] = views.real->size();
  r["synthetic_views"] = views.synthetic ? views.synthetic->size() : 0;
  r["grid"] = o.grid;
  r["batch"] = o.batch;
  r["width"] = o.width;
  r["params"] = net::parameter_count(train_options(o, views, 1).config);
  r["steps"] = o.steps;
  r["step_ms"] = step * 1e3;
  r["step_cpu_ms"] = cpu * 1e3;
  r["samples_per_s"] = o.batch / step;
  r["prepare_ms"] = median(prepare) * 1e3;
  r["host_wait_ms"] = median(host) * 1e3;
  r["device_ms"] = median(device) * 1e3;
  r["dispatches_per_step"] = dispatches / size_t(o.steps);
  r["submits_per_step"] = (cuts + size_t(o.steps)) / size_t(o.steps);  // one per recording of the chain
  r["rows_computed"] = rows / uint64_t(o.steps);  // mean per step: the batch's non-empty cells
  r["cells"] = uint64_t(o.batch) * o.grid * o.grid;
  add_eigen_reference(r, o, step);
  // Device time by kernel family: a separate profiled run (timestamps serialize the dispatches), mean of up to three
  // steps after a warm-up.
  {
    rt::ContextOptions profiled;
    profiled.profile = true;
    rt::Context pctx(profiled);
    if (pctx.profiling()) {
      const int n = std::min(o.steps, 3);
      net::Trainer p(pctx, train_options(o, views, uint64_t(n) + 1), *views.all);
      nlohmann::json sum = nlohmann::json::object();
      net::Trainer::Callbacks pcb;
      pcb.on_step = [&](uint32_t s, const net::LossValues&) {
        if (s > 1) add_layer_times(sum, layer_times(p.network().recording(net::Network::Pass::TrainStep)));
      };
      p.run(pcb);
      for (auto& [k, v] : sum.items()) v = v.get<double>() / n;
      r["layer_ms"] = sum;
    }
  }
  if (!o.no_peer) add_training_peer(r, o, o.batch / step);
  if (o.json) {
    std::cout << r.dump(2) << "\n";
    return 0;
  }
  std::printf("device: %s\nworkspace %s: %zu real + %zu synthetic views; grid %d, width %g, %lld parameters, batch %d\n",
              ctx.info().name.c_str(), o.workspace.c_str(), views.real->size(),
              views.synthetic ? views.synthetic->size() : size_t(0), o.grid, o.width,
              (long long)r["params"].get<int64_t>(), o.batch);
  std::printf("training step (median of %d after one warm-up): %.1f ms wall, %.1f ms CPU (every thread), %.1f samples/s\n",
              o.steps, step * 1e3, cpu * 1e3, o.batch / step);
  std::printf("  device (the recorded step replayed, the loss read back): %.1f ms\n", median(device) * 1e3);
  std::printf("  host work the device waited for (the next batch awaited, the upload): %.1f ms\n", median(host) * 1e3);
  std::printf("  the batch prepared beside the step before (views fetched, rebuilt, encoded): %.1f ms\n",
              median(prepare) * 1e3);
  std::printf("%zu dispatches in %zu submit(s) per step; %llu of %llu cell rows computed per step (mean)\n",
              r["dispatches_per_step"].get<size_t>(), r["submits_per_step"].get<size_t>(),
              (unsigned long long)r["rows_computed"].get<uint64_t>(), (unsigned long long)r["cells"].get<uint64_t>());
  print_eigen_reference(r);
  if (r.contains("peer")) print_training_peer(r, ", random batch");
  if (r.contains("layer_ms")) print_layer_times(r["layer_ms"], "mean of a separate profiled run's steps");
  return 0;
}

}  // namespace sppnet::apps
