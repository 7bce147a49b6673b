#include "apps/bench.h"

#include <string>

#include "apps/bench/bench_gemm.h"
#include "apps/bench/bench_ranks.h"
#include "apps/bench/bench_train.h"
#include "apps/cli_common.h"

namespace sppnet::apps {

void add_bench_commands(CLI::App& app, BenchTrainFromWorkspace train_from_workspace) {
  auto* bench = app.add_subcommand("bench", "benchmarks; each measures its reference in the same run");
  bench->require_subcommand(1);
  auto* o = new BenchGemmOptions;  // lives as long as the App (the process)
  auto* gemm = bench->add_subcommand("gemm", "every GEMM of an SPP-Net training step: Vulkan kernel vs Eigen");
  gemm->add_flag("--json", o->json, "print one JSON document");
  gemm->add_option("--grid", o->grid, "grid size (16 indoor, 32 outdoor)")->check(CLI::IsMember({16, 32}));
  gemm->add_option("--batch", o->batch, "views per batch")->check(CLI::Range(1, 4096));
  gemm->add_option("--width", o->width, "the paper's \"width\" of the network whose products are timed (0.25, 1, 4)")
      ->check(CLI::Range(0.01, 16.0));
  gemm->add_option("--reps", o->reps, "timed runs per side")->check(CLI::Range(1, 1000));
  gemm->add_option("--tile", o->tile, "register tile LXxLY/TMxTN, or LXxLYcC/TMxTN with C of each 8-lane vector's lanes on columns (default: the "
                   "device's)");
  gemm->add_option("--only", o->only, "only layers whose name contains this text");
  gemm->callback([o] { verb_status = bench_gemm(*o); });

  auto* t = new BenchTrainOptions;
  auto* ranks = new int(0);
  for (const char* verb : {"train", "infer"}) {
    bool train = std::string(verb) == "train";
    auto* cmd = bench->add_subcommand(verb, train ? "SPP-Net training throughput vs the PyTorch peer"
                                                  : "single-view inference latency vs the PyTorch peer");
    cmd->add_flag("--json", t->json, "print one JSON document");
    cmd->add_option("--grid", t->grid, "grid size")->check(CLI::IsMember({16, 32}));
    if (train) cmd->add_option("--batch", t->batch, "views per batch")->check(CLI::Range(1, 4096));
    cmd->add_option("--fill", t->fill, "fraction of filled grid cells")->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--width", t->width, "the paper's \"width\": a multiplier of the parameter count (0.25, 1, 4)")
        ->check(CLI::Range(0.01, 16.0));
    cmd->add_option("--bin-pooling", t->bin_pooling, "each pyramid bin's max or mean over its cells (train --bin-pooling)")
        ->check(CLI::IsMember({"max", "mean"}));
    cmd->add_option("--steps", t->steps, "timed steps")->check(CLI::Range(1, 1000));
    cmd->add_option("--peer", t->peer, "path of the PyTorch reference (default scripts/torch_reference.py)");
    cmd->add_flag("--no-peer", t->no_peer, "skip the PyTorch peer");
    cmd->add_option("--peer-device", t->peer_device,
                    "where the PyTorch peer runs: cpu (this machine's threads) or cuda (beside a GPU's Vulkan "
                    "driver; the interpreter: SPPNET_PEER_PYTHON)")
        ->check(CLI::IsMember({"cpu", "cuda"}));
    CLI::Option* ranks_option = nullptr;
    if (train)
      ranks_option = cmd->add_option("--ranks", *ranks,
                      "N: mpirun -np N data-parallel ranks (one lavapipe thread each) against one process of N threads")
          ->check(CLI::Range(2, 64));
    if (train && train_from_workspace) {
      auto* ws = cmd->add_option("--workspace", t->workspace,
                                 "time the training loop itself on this workspace's views (host work included) "
                                 "instead of a random batch; --grid, --width and --batch as given")
                     ->check(CLI::ExistingDirectory);
      cmd->add_flag("--synthetic", t->synthetic, "the workspace's synthetic views join its real ones")->needs(ws);
      ws->excludes("--fill")->excludes(ranks_option);
    }
    cmd->callback([t, train, ranks, train_from_workspace] {
      verb_status = !train                   ? bench_infer(*t)
                    : *ranks                 ? bench_train_ranks(*t, *ranks)
                    : !t->workspace.empty() ? train_from_workspace(*t)
                                             : bench_train(*t);
    });
  }
}

}  // namespace sppnet::apps
